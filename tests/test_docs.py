"""The documentation states what the repository holds: docs/results.md is what its generator
makes from the committed files, and no file speaks of how the project was made."""

import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_results_page_is_generated_from_the_committed_files():
    out = subprocess.run(
        [sys.executable, os.path.join(ROOT, "benchmarks", "results_doc.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_readme_is_for_a_user():
    text = open(os.path.join(ROOT, "README.md")).read()
    assert len(text.encode()) <= 15_000
    assert "<!-- test-command -->" in text and "python -m rlbench.study study=quick" in text
    for link in re.findall(r"\]\(((?:docs|benchmarks)/[^)#]+)\)", text):
        assert os.path.exists(os.path.join(ROOT, link)), link


def test_no_file_speaks_of_how_the_project_was_made():
    tracked = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True
    ).stdout.split()
    if not tracked:  # not a checkout (an unpacked archive): nothing to check
        return
    pattern = re.compile("session [0-9]|\\bcall [A-Z]\\b|" + "GPU" + " log", re.IGNORECASE)
    found = []
    for path in tracked:
        if path.startswith("benchmarks/results/") or not path.endswith(
            (".py", ".md", ".yaml", ".toml", ".sh", ".txt")
        ):
            continue
        with open(os.path.join(ROOT, path), errors="replace") as f:
            if pattern.search(f.read()):
                found.append(path)
    assert not found, found
