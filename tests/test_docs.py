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


def _cells(row: str) -> int:
    """Cells of a Markdown table row, not counting escaped pipes inside a cell."""
    return len(re.split(r"(?<!\\)\|", row.strip().strip("|")))


def test_every_table_in_the_docs_has_as_many_headers_as_columns():
    """A generated or hand-written table whose header names more or fewer columns than its rows
    hold labels every column after the slip wrongly."""
    bad = []
    for name in ["README.md", *(os.path.join("docs", f) for f in os.listdir(f"{ROOT}/docs"))]:
        if not name.endswith(".md"):
            continue
        lines = open(os.path.join(ROOT, name)).read().splitlines()
        for i in range(1, len(lines)):
            if re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[i].strip()) and lines[i - 1].startswith(
                "|"
            ):
                width = _cells(lines[i])
                j = i + 1
                while j < len(lines) and lines[j].startswith("|"):
                    if _cells(lines[j]) != width:
                        bad.append(f"{name}:{j + 1}")
                    j += 1
                if _cells(lines[i - 1]) != width:
                    bad.append(f"{name}:{i} (header)")
    assert not bad, bad
