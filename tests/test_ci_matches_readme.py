"""The README's first section holds exactly two set-up commands (build + install + main job,
then every test), and `.ci/run` runs the second one verbatim (issue 11 item 11, issue 9 item 8:
formatting and lints are part of the test command)."""

import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir)


def _setup_commands():
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = text.split("## Set up and run", 1)[1].split("\n## ", 1)[0]
    block = section.split("```bash", 1)[1].split("```", 1)[0]
    return [line for line in block.strip().splitlines() if line.strip() and not line.startswith("#")]


def test_readme_has_two_setup_commands_and_ci_runs_the_second_verbatim():
    cmds = _setup_commands()
    assert len(cmds) == 2, cmds
    assert cmds[0].startswith("python3 -m pip install .") and cmds[0].endswith("vbikit")
    test_cmd = cmds[1]
    for part in ("cargo fmt --check", "cargo clippy --release --all-targets -- -D warnings", "cargo test --release",
                 "python3 -m pytest"):
        assert part in test_cmd
    with open(os.path.join(ROOT, ".ci", "run"), encoding="utf-8") as f:
        ci = [line.strip() for line in f if line.strip() and not line.lstrip().startswith("#")]
    assert test_cmd in ci
