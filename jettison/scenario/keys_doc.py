"""docs/scenario-keys.md, generated from the declarations: `python -m jettison.scenario.keys_doc`.

With --check, exits 1 (and says so) when the file differs from what the declarations give.
"""

from __future__ import annotations

import sys
from pathlib import Path

from jettison.settings.doc import tables_markdown

from .schema import scenario_spec

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenario-keys.md"
HEADER = """# Scenario keys

Every table and key a scenario file may hold, generated from the declarations
(`jettison/scenario/schema.py` and each service's `settings.py`) by
`python -m jettison.scenario.keys_doc`; a test fails when this file and the
declarations differ. Units are SI; `none` as a default means "absent": the key's
doc says what is used then. `<name>` stands for a name you choose. Every number
must be finite (TOML's `inf` and `nan` are refused) unless its row says otherwise.

"""


def keys_markdown() -> str:
    return HEADER + tables_markdown(scenario_spec())


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = keys_markdown()
    if "--check" in argv:
        if DOC.read_text() != text:
            print(f"{DOC} differs from the declarations: run python -m jettison.scenario.keys_doc")
            return 1
        return 0
    DOC.write_text(text)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
