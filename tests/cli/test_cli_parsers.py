"""Each command's parser beside its run function: the modules of ``COMMANDS`` hold both, the
skeleton adds them in the order of the help, and ``simulate --help`` lists every strategy."""

from __future__ import annotations

import argparse

from ddr_escape.cli import build_parser
from ddr_escape.cli._parser import COMMANDS
from ddr_escape.cli._play import strategy_help
from ddr_escape.sim._strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES

from in_process import run


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


def test_each_command_module_holds_its_parser_and_its_run_function():
    for name, module in COMMANDS.items():
        assert callable(getattr(module, f"add_{name}")), (module.__name__, name)
        assert callable(getattr(module, f"run_{name}")), (module.__name__, name)


def test_the_parser_adds_every_command_in_order():
    subs = _subcommands(build_parser())
    assert list(subs) == list(COMMANDS)
    for name, sub in subs.items():
        assert sub.get_default("command_module") == COMMANDS[name].__name__.rpartition(".")[2]


def test_the_strategy_help_lists_every_strategy_in_order():
    lines = strategy_help().splitlines()
    evader = lines.index("evader strategies (--evader):")
    pursuer = lines.index("pursuer strategies (--pursuer):")
    names = [line.split()[0] for line in lines]
    assert names[evader + 1 : pursuer] == list(EVADER_STRATEGIES)
    assert names[pursuer + 1 :] == list(PURSUER_STRATEGIES)
    assert all(len(line.split(maxsplit=1)) == 2 for line in lines)  # every name has a summary


def test_the_strategy_help_is_the_one_of_simulate_help(capsys):
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0
    assert "\n" + strategy_help() + "\nexamples:\n" in out
    assert strategy_help() == (
        "evader strategies (--evader):\n"
        "  optimal     the paper's optimal feedback: rotate in place, then translate at full "
        "speed\n"
        "  flee        turn in place to face away from the region's centre, then drive forward\n"
        "  straight    drive along the current heading at full speed (backward if the centre is "
        "ahead)\n"
        "pursuer strategies (--pursuer):\n"
        "  optimal     the paper's optimal feedback: a straight line at full speed (eq. 13)\n"
        "  chase       full speed straight at the robot\n"
        "  stationary  stay put (speed 0)\n"
    )
