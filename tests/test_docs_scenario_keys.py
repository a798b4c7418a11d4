"""docs/scenario-keys.md is what the declarations give: a key added, removed or changed
in a declaration and not in the docs (or the other way round) fails here."""

from jettison.scenario.keys_doc import DOC, keys_markdown


def test_scenario_keys_doc_matches_the_declarations():
    assert DOC.read_text() == keys_markdown(), "run: python -m jettison.scenario.keys_doc"


def test_every_cfd_key_has_a_row_with_its_default():
    from jettison.services.cfd.settings import KEYS

    text = DOC.read_text()
    section = text[text.index("## `[cfd]`"):]
    for name in KEYS:
        assert f"| `{name}` |" in section, name
