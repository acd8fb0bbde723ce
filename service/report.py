"""The demo's report as one HTML page: every transcript and every picture ``taskkb demo`` made.

The scenarios ``say`` lines of a small Markdown subset (``#`` headings, ``- `` list items,
fenced and four-space-indented blocks for transcripts and tables, ``![alt](file)`` pictures);
:func:`write_html` turns them into ``report.html`` beside the pictures, with no script and no
style fetched from elsewhere. A line that names a picture file of the report folder (``Path:
lab-patrol-path.png``) gets that picture shown under it, and the pictures no line named are
shown at the end, so the page holds every one.
"""

from __future__ import annotations

import re
from html import escape
from pathlib import Path

PICTURE = re.compile(r"[\w./-]+\.(?:png|svg)\b")
IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
STYLE = """
body { font: 15px/1.45 "DejaVu Sans", system-ui, sans-serif; max-width: 1100px; margin: 1.5em auto;
       padding: 0 1em; color: #222; background: #fbfbf9; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; margin-top: 1.8em; border-bottom: 1px solid #ddd; }
h3 { font-size: 1.05em; margin-top: 1.3em; }
pre { background: #fff; border: 1px solid #ddd; padding: .6em .8em; overflow-x: auto;
      font-size: .85em; line-height: 1.35; }
figure { margin: .8em 0 1.2em; } figure img { max-width: 100%; border: 1px solid #ddd;
      background: #fff; } figcaption { color: #666; font-size: .85em; }
nav.toc { background: #fff; border: 1px solid #ddd; padding: .5em 1em; }
nav.toc a { color: #1c5d99; }
"""


def _inline(text: str) -> str:
    out = escape(text)
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", out)


def _figure(src: str, alt: str) -> str:
    return (f'<figure><img src="{escape(src)}" alt="{escape(alt)}">'
            f"<figcaption>{escape(alt)}</figcaption></figure>")


def _picture_of(token: str, folder: Path) -> str | None:
    """The report-relative path of a picture a line names, when it is in the folder."""
    p = Path(token)
    for candidate in (p, Path(p.name)):
        try:
            rel = (folder / candidate).resolve().relative_to(folder.resolve())
        except ValueError:
            rel = None
        if rel is not None and (folder / rel).is_file():
            return rel.as_posix()
        if p.is_absolute() and p.is_file():
            try:
                return p.resolve().relative_to(folder.resolve()).as_posix()
            except ValueError:
                pass
    return None


def to_html(lines: list[str], folder: Path, title: str = "taskkb demo report") -> str:
    """The page for the report ``lines`` whose pictures live in ``folder``."""
    body: list[str] = []
    toc: list[tuple[str, str]] = []
    shown: set[str] = set()
    in_fence = False
    block: list[str] = []
    in_list = False

    def flush_block():
        if block:
            body.append("<pre>" + escape("\n".join(block)) + "</pre>")
            block.clear()

    def close_list():
        nonlocal in_list
        if in_list:
            body.append("</ul>")
            in_list = False

    for line in lines:
        if line.startswith("```"):
            if in_fence:
                flush_block()
            else:
                close_list()
            in_fence = not in_fence
            continue
        if in_fence or (line.startswith("    ") and line.strip()):
            if not in_fence:
                close_list()
            block.append(line[4:] if not in_fence else line)
            continue
        flush_block()
        heading = re.match(r"(#{1,4}) (.*)", line)
        images = IMAGE.findall(line)
        if heading:
            close_list()
            level, text = len(heading.group(1)), heading.group(2)
            anchor = f"s{sum(1 for b in body if b.startswith('<h'))}"
            if level == 2:
                toc.append((anchor, text))
            body.append(f'<h{level} id="{anchor}">{_inline(text)}</h{level}>')
        elif images and IMAGE.sub("", line).strip() == "":
            close_list()
            for alt, src in images:
                rel = _picture_of(src, folder) or src
                shown.add(rel)
                body.append(_figure(rel, alt))
        elif line.startswith("- "):
            if not in_list:
                body.append("<ul>")
                in_list = True
            body.append(f"<li>{_inline(line[2:])}</li>")
        elif not line.strip():
            close_list()
        else:
            close_list()
            body.append(f"<p>{_inline(line)}</p>")
        if not heading and not images:
            for token in PICTURE.findall(line):
                rel = _picture_of(token, folder)
                if rel and rel not in shown:
                    shown.add(rel)
                    body.append(_figure(rel, rel))
    flush_block()
    close_list()
    rest = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")
                  if p.suffix in (".png", ".svg") and p.is_file())
    rest = [r for r in rest if r not in shown
            and not (r.endswith(".svg") and r[:-4] + ".png" in shown)
            and not (r.endswith(".png") and r[:-4] + ".svg" in shown)]
    if rest:
        toc.append(("more", "More pictures"))
        body.append('<h2 id="more">More pictures</h2>')
        body.extend(_figure(r, r) for r in rest)
    nav = "".join(f'<li><a href="#{a}">{_inline(t)}</a></li>' for a, t in toc)
    return ("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>\n"
            f'<nav class="toc"><b>Contents</b><ul>{nav}</ul></nav>\n'
            + "\n".join(body) + "\n</body></html>\n")


def write_html(lines: list[str], folder: Path, name: str = "report.html") -> Path:
    """Write the page for ``lines`` into ``folder``; returns its path."""
    path = folder / name
    path.write_text(to_html(lines, folder), encoding="utf-8")
    return path
