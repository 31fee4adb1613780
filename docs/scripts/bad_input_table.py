"""The table of bad inputs (docs/validation/bad_input.md) from the cases that
tests/unit/test_bad_input.py walks: each command's exit code and its one line.

    PYTHONPATH=. python docs/scripts/bad_input_table.py > docs/validation/bad_input.md
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from click.testing import CliRunner

import forcechain as fc
from forcechain.cli import main
from tests.unit.test_bad_input import CLI_CASES, _api_cases, make_place


def main_() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "p"
        base.mkdir()
        make_place(base)
        rows = []
        for args, _ in CLI_CASES:
            new = Path(tmp) / "new"
            argv = [a.format(p=base, new=new) for a in args.split()]
            cwd = os.getcwd()
            os.chdir(tmp)
            try:
                res = CliRunner().invoke(main, argv)
            finally:
                os.chdir(cwd)
            line = res.stderr.strip().replace(str(base), "P").replace(str(new), "NEW")
            shown = args.replace("{p}", "P").replace("{new}", "NEW")
            rows.append((f"`forcechain {shown}`", res.exit_code, line))
        for name, call in _api_cases(base, Path(tmp) / "new"):
            try:
                call()  # type: ignore[operator]
                rows.append((f"API `{name}`", "returned", ""))
            except fc.ConfigError as err:
                rows.append((f"API `{name}`", "ConfigError", str(err).replace(str(base), "P")))
    print("# Bad input: what each kind gets\n")
    print(
        f"{len(rows)} kinds of bad input, every one walked by `tests/unit/test_bad_input.py` "
        "(exit 2 or ConfigError, one line, no traceback, nothing created). `P`: a directory "
        "with a complete tiny run `P/run`, a damaged copy `P/damaged`, a TOML file, a text "
        "file and an empty directory; `NEW`: a path that must not appear. Made by "
        "`python docs/scripts/bad_input_table.py`.\n"
    )
    print("| input | exit | message |")
    print("|---|---|---|")
    for inp, code, line in rows:
        print(f"| {inp} | {code} | {line.replace('|', '/')} |")


if __name__ == "__main__":
    main_()
