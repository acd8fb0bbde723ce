"""The demo's HTML report (service/report.py): headings, transcripts and every picture."""

from __future__ import annotations

import re

from service.report import to_html, write_html

PNG = b"\x89PNG\r\n\x1a\n"


def test_report_page_holds_every_picture_and_transcript(tmp_path):
    (tmp_path / "dialog").mkdir()
    for name in ("lab-patrol-path.png", "dialog/patrol-the-lab.png", "dialog/patrol-the-lab.svg",
                 "stray.png", "task-graph.svg"):
        (tmp_path / name).write_bytes(PNG)
    lines = ["# taskkb demo report", "", "## Teaching <by> dialog", "```", "  'Come here'",
             "  <Ok.>", "```", "![patrol the lab](dialog/patrol-the-lab.png)",
             "- Sim(Sweep, Wipe) = 0.67", "Path: lab-patrol-path.png; scene: missing.png",
             f"Picture: {tmp_path / 'task-graph.svg'}", "    t=  1.0  pick bowl"]
    page = write_html(lines, tmp_path).read_text()
    assert page.startswith("<!doctype html>")
    assert '<h2 id="s1">Teaching &lt;by&gt; dialog</h2>' in page
    assert "<pre>  &#x27;Come here&#x27;\n  &lt;Ok.&gt;</pre>" in page
    assert "<pre>t=  1.0  pick bowl</pre>" in page
    assert "<li>Sim(Sweep, Wipe) = 0.67</li>" in page
    srcs = re.findall(r'<img src="([^"]+)"', page)
    # named pictures where they are named, in the folder's terms; the rest at the end; the
    # SVG twin of a shown PNG is not shown twice; a missing file is not shown
    assert srcs == ["dialog/patrol-the-lab.png", "lab-patrol-path.png", "task-graph.svg",
                    "stray.png"]
    assert "missing.png" not in srcs
    assert 'href="#more"' in page and 'href="#s1"' in page
    assert "http" not in page  # nothing fetched from elsewhere
    ids = re.findall(r' id="(s\d+)"', page)
    assert len(ids) == len(set(ids))  # every heading its own anchor


def test_report_page_escapes_what_it_quotes(tmp_path):
    page = to_html(["<script>alert(1)</script>", "`SELECT ?x`"], tmp_path)
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert "<code>SELECT ?x</code>" in page
