"""The README's library example runs as printed; its two set-up commands are the ones CI uses."""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_library_example_runs(monkeypatch) -> None:
    """Every line of the README's library example executes (from the repository root, where its
    example paths point); the certificate it makes re-checks."""
    blocks = _python_blocks((ROOT / "README.md").read_text())
    assert len(blocks) == 2 and "from graspq_verify import" in blocks[0]
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["verify_certificate"](namespace["g"], namespace["cert"])
    assert len(namespace["result"].values) == len(namespace["batch"])


def test_objects_example_runs(monkeypatch) -> None:
    """The README's real-objects example executes; its jaw grasp's minimum friction re-checks."""
    import warnings

    from graspq_verify import verify_min_friction

    block = _python_blocks((ROOT / "README.md").read_text())[1]
    assert "from graspq_verify.objects import" in block
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the mustard bottle is not watertight: it says so
        exec(compile(block, "README.md", "exec"), namespace)
    g = namespace["g"]
    assert g.meta["object"] and verify_min_friction(g, namespace["min_friction"](g))


def test_setup_commands_match_ci() -> None:
    """The README's test command is the last step of ``.ci/run``."""
    readme = (ROOT / "README.md").read_text()
    commands = re.findall(r"```bash\n(.*?)\n```", readme, flags=re.S)
    assert len(commands) == 2, commands
    assert commands[1] in (ROOT / ".ci" / "run").read_text().splitlines()
    assert os.path.exists(ROOT / commands[0].split("certify ")[1])
