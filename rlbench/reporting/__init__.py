"""What a reader sees of saved runs: the report's sections (written as report.md and
report.html), the robustness section, and videos."""
