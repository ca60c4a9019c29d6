"""Every subcommand's --help prints (argparse formats each help string with %: a bare '%' in a
help text crashed `pushbelt clamping-map --help`)."""
import pytest

from pushbelt.cli import COMMANDS, main


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_help_prints_and_exits_zero(capsys, command):
    assert main([command, "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: pushbelt") and command in out
