"""The README stays true: its set-up commands are the ones CI runs, and it lists every case key."""
import dataclasses
from pathlib import Path

from pushbelt.case import SECTIONS
from pushbelt.case_table import rows

ROOT = Path(__file__).resolve().parents[2]


def test_readme_lists_every_case_key_with_its_reason():
    text = (ROOT / "README.md").read_text()
    missing = [f"{cls.name}.{f.name}" for cls in SECTIONS for f in dataclasses.fields(cls)
               if f"`{cls.name}.{f.name}`" not in text]
    assert not missing, f"README lacks {missing}: regenerate its default-case table"


def test_readme_case_table_rows_are_the_schemas():
    """Each key's row (default, unit, range, reason) is the schema's, to the character: a
    changed default or reason cannot leave the README behind."""
    text = (ROOT / "README.md").read_text()
    stale = [row.split(" | ")[0] for row in rows() if row not in text]
    assert not stale, (f"README rows out of date: {stale}; paste the output of "
                       f"`python -m pushbelt.case_table` over its default-case table")


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "python -m pytest -q" in readme and "python -m pytest -q" in ci
    assert 'pip install -e ".[test,dist]"' in readme and '-e ".[test,dist]"' in ci
