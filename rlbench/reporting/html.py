"""report.html: the report's sections (``rlbench.reporting.report.sections``, the same list report.md is
written from) as one page that opens from the disk with no server and no network. Its style
and script are inline; its figures and videos are the files beside it, by relative paths.

Beyond the Markdown: every table sorts by a column (click its header), figures scale with the
window, each run's mosaic video plays inline (muted, looping) in the gaits section with its seeds'
videos one click away, and each run's row of the final-return table links to its videos. Where
a run has no video, the page says why (the study's rendering probe, a still kept without its
MP4s, or the command that films it).
"""

from __future__ import annotations

import html
import json
import os
import re

import numpy as np

from rlbench.storage import layout

STYLE = """
body { font: 15px/1.5 system-ui, sans-serif; max-width: 1200px; margin: 0 auto; padding: 1em;
       color: #222; }
h1, h2, h3 { line-height: 1.2; } h2 { border-bottom: 1px solid #ddd; padding-bottom: .2em; }
img, video { max-width: 100%; height: auto; }
figure { margin: .5em 0; }
table { border-collapse: collapse; margin: .5em 0; font-size: 13px; display: block;
        overflow-x: auto; }
th, td { border: 1px solid #ddd; padding: .25em .5em; white-space: nowrap; }
th { background: #f4f4f4; cursor: pointer; user-select: none; }
th.asc::after { content: " \\25B2"; } th.desc::after { content: " \\25BC"; }
td.num, th.num { text-align: right; }
code { background: #f4f4f4; padding: 0 .2em; font-size: 90%; }
.run { border: 1px solid #ddd; padding: .5em 1em; margin: 1em 0; }
.note { color: #666; font-style: italic; }
"""

# click a header to sort by its column (numbers by value, the rest as text), again to reverse
SCRIPT = """
function cellValue(td) {
  const t = td.textContent.trim();
  const m = t.replace(/,/g, '').match(/^-?[0-9.]+(e-?[0-9]+)?/);
  return m ? parseFloat(m[0]) : t.toLowerCase();
}
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      const body = table.tBodies[0];
      const rows = Array.from(body.rows);
      const asc = !th.classList.contains('asc');
      table.querySelectorAll('th').forEach(h => h.classList.remove('asc', 'desc'));
      th.classList.add(asc ? 'asc' : 'desc');
      rows.sort(function (a, b) {
        const x = cellValue(a.cells[col]), y = cellValue(b.cells[col]);
        const c = (typeof x === typeof y) ? (x < y ? -1 : x > y ? 1 : 0)
                                          : (typeof x === 'number' ? -1 : 1);
        return asc ? c : -c;
      });
      rows.forEach(r => body.appendChild(r));
    });
  });
});
"""


def inline(text: str) -> str:
    """One line of rlbench's Markdown as HTML: `code`, **bold** and [text](link)."""
    out, pos = [], 0
    for m in re.finditer(r"`([^`]*)`", text):
        out += [_spans(text[pos : m.start()]), f"<code>{html.escape(m.group(1))}</code>"]
        pos = m.end()
    return "".join([*out, _spans(text[pos:])])


def _spans(text: str) -> str:
    text = html.escape(text, quote=False)
    text = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", text)
    return re.sub(
        r"\[([^\]]+)\]\(([^)\s]+)\)",
        lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>',
        text,
    )


def _cells(row: str) -> list[str]:
    return [c.strip() for c in re.split(r"(?<!\\)\|", row.strip().strip("|"))]


def table(lines: list[str], links: dict[str, str] | None = None) -> str:
    """A Markdown table as a sortable HTML table; ``links``: first-column text -> href."""
    head, align, *rows = lines
    right = [c.endswith(":") for c in _cells(align)]
    cls = lambda i: ' class="num"' if i < len(right) and right[i] else ""
    parts = ['<table class="sortable"><thead><tr>']
    parts += [f"<th{cls(i)}>{inline(c)}</th>" for i, c in enumerate(_cells(head))]
    parts.append("</tr></thead><tbody>")
    for row in rows:
        cells = _cells(row)
        shown = [inline(c) for c in cells]
        if links and cells and cells[0] in links:
            shown[0] = f'<a href="{links[cells[0]]}">{shown[0]}</a>'
        parts.append("<tr>" + "".join(f"<td{cls(i)}>{c}</td>" for i, c in enumerate(shown)))
        parts.append("</tr>")
    return "".join([*parts, "</tbody></table>"])


def block(text: str, links: dict[str, str] | None = None) -> str:
    """A Markdown block (paragraphs split by blank lines) as HTML."""
    out = []
    for chunk in re.split(r"\n\s*\n", text.strip()):
        lines = chunk.splitlines()
        if not lines:
            continue
        if lines[0].startswith("#"):
            level = len(lines[0]) - len(lines[0].lstrip("#"))
            out.append(f"<h{level}>{inline(lines[0][level:].strip())}</h{level}>")
            lines = lines[1:]
            if not lines:
                continue
        if lines[0].startswith("|"):
            out.append(table(lines, links))
        elif all(re.fullmatch(r"!\[[^\]]*\]\([^)]+\)", ln.strip()) for ln in lines):
            for ln in lines:
                alt, src = re.fullmatch(r"!\[([^\]]*)\]\(([^)]+)\)", ln.strip()).groups()
                out.append(
                    f'<figure><img src="{html.escape(src)}" alt="{html.escape(alt)}"></figure>'
                )
        elif all(ln.startswith("- ") for ln in lines):
            out.append("<ul>" + "".join(f"<li>{inline(ln[2:])}</li>" for ln in lines) + "</ul>")
        else:
            out.append(f"<p>{inline(' '.join(lines))}</p>")
    return "\n".join(out)


def anchor(label: str) -> str:
    return "run-" + re.sub(r"[^A-Za-z0-9_-]+", "-", label)


def _why_no_video(out_dir: str) -> str | None:
    """The study's reason for skipping its videos (its rendering probe's), where it has one."""
    path = os.path.join(out_dir, layout.RENDER)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        found = json.load(f)
    return None if found.get("backend") else found.get("reason", "nothing renders here")


def videos(runs: list[dict], out_dir: str) -> str:
    """Each run's mosaic playing inline and a row per seed linking to its own video."""
    from rlbench.analysis.curves import name
    from rlbench.analysis.format import ret

    skipped = _why_no_video(out_dir)
    parts = ["<h3>Videos</h3>"]
    for d in dict.fromkeys(r["dir"] for r in runs):
        views = [r for r in runs if r["dir"] == d]
        rel = os.path.relpath(d, out_dir)
        where = os.path.join(d, layout.VIDEOS)
        label = name(views[0]) if len(views) == 1 else os.path.basename(d)
        parts.append(f'<div class="run" id="{anchor(label)}"><h4>{html.escape(label)}</h4>')
        if os.path.exists(os.path.join(where, layout.MOSAIC)):
            parts.append(
                f'<video src="{rel}/videos/mosaic.mp4" autoplay muted loop playsinline controls '
                'preload="auto"></video>'
            )
        elif os.path.exists(os.path.join(where, layout.MOSAIC_STILL)):
            parts.append(
                f'<figure><img src="{rel}/videos/mosaic.png" alt="{html.escape(label)} mosaic">'
                '</figure><p class="note">This run\'s MP4s are not kept here; the still is '
                "its mosaic's middle frame.</p>"
            )
        else:
            why = (
                f"videos skipped: {skipped}"
                if skipped
                else (f"no video yet (<code>python -m rlbench.video {html.escape(rel)}</code>)")
            )
            parts.append(f'<p class="note">{html.escape(why) if skipped else why}</p>')
        rows = []
        for r in views:
            g = r.get("gymnasium")
            for j, final in enumerate(np.asarray(r["final"], float)):
                seed = (r.get("trials") or range(len(r["final"])))[j]
                video = os.path.join(where, f"seed_{seed}.mp4")
                link = (
                    f'<a href="{rel}/videos/seed_{seed}.mp4">seed_{seed}.mp4</a>'
                    if os.path.exists(video)
                    else ""
                )
                gym = (
                    ret(g["gymnasium_mean_per_seed"][seed])
                    if g and "gymnasium_mean_per_seed" in g
                    else ""
                )
                rows.append(
                    f'<tr><td>{html.escape(name(r))}</td><td class="num">{seed}</td>'
                    f'<td class="num">{ret(final)}</td><td class="num">{gym}</td>'
                    f"<td>{link}</td></tr>"
                )
        parts.append(
            '<table class="sortable"><thead><tr><th>run</th><th class="num">seed</th>'
            '<th class="num">final return</th><th class="num">Gymnasium</th><th>video</th>'
            "</tr></thead><tbody>" + "".join(rows) + "</tbody></table></div>"
        )
    return "\n".join(parts)


def page(parts: list, runs: list[dict], out_dir: str) -> str:
    """The whole page: every section of ``parts`` in order, and the videos in the gaits one."""
    from rlbench.analysis.curves import name

    links = {
        name(r): "#" + anchor(name(r) if _one_view(runs, r) else os.path.basename(r["dir"]))
        for r in runs
    }
    body = ["<h1>rlbench report</h1>"]
    for part in parts:
        if part.title:
            body.append(f"<h2>{inline(part.title)}</h2>")
        for b in part.blocks:
            body.append(block(b, links if part.key == "returns" else None))
        if part.key == "gaits":
            body.append(videos(runs, out_dir))
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>rlbench report</title><style>{STYLE}</style></head><body>\n"
        + "\n".join(body)
        + f"\n<script>{SCRIPT}</script></body></html>\n"
    )


def _one_view(runs: list[dict], r: dict) -> bool:
    return sum(x["dir"] == r["dir"] for x in runs) == 1
