"""The README's default-case table, generated from the case schema (every key with its default,
unit, allowed range and source or reason), so the two cannot drift: tests/unit/test_readme.py
checks every row, `python -m pushbelt.case_table` prints the table to paste."""
from __future__ import annotations

import dataclasses

from pushbelt.case import SECTIONS, Case
from pushbelt.schema import spec_of


def _default(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (list, tuple, dict)):
        return "(schedule, see `pushbelt case --default`)"
    return str(value)


def rows() -> list[str]:
    """One markdown row per case key, in section and field order."""
    case = Case()
    out = []
    for cls in SECTIONS:
        section = getattr(case, cls.name)
        for f in dataclasses.fields(cls):
            spec = spec_of(f)
            value = getattr(section, f.name)
            structured = isinstance(value, (list, tuple, dict))
            allowed = ("-" if structured else "true or false" if isinstance(value, bool)
                       else spec.describe())
            out.append(f"| `{cls.name}.{f.name}` | {_default(value)} | {spec.unit or '-'} | "
                       f"{allowed} | {spec.doc} |")
    return out


def table() -> str:
    return "\n".join(["| key | default | unit | allowed | source or reason |",
                      "|---|---|---|---|---|", *rows()])


if __name__ == "__main__":
    print(table())
