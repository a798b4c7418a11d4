"""How settings are declared, validated and documented (imports nothing else of jettison).

- keys.py      the declaration language: Key, Table, NamedTables, Variant, checks
- section.py   a service's section as frozen dataclasses (`setting` fields): the
               declaration is the typed settings object the service receives
- validate.py  a parsed table against its declaration, defaults filled in
- doc.py       the key tables of docs/, generated from the declarations
"""

from .keys import REQUIRED, Key, NamedTables, ScenarioError, Table, Variant
from .section import from_table, section_keys, setting

__all__ = ["REQUIRED", "Key", "NamedTables", "ScenarioError", "Table", "Variant", "from_table",
           "section_keys", "setting"]
