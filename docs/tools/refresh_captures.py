#!/usr/bin/env python3
"""Rewrite every TUI screen capture in README.md and docs/*.md from its snapshot file.

A capture is the block between `<!-- snapshot: tests/tui/snapshots/<file>.snap -->` and
`<!-- /snapshot -->`; `tests/tui/tui_doc_captures.rs` fails when one differs from its snapshot.
Run from the repository root after the snapshots change (`INSTA_UPDATE=always cargo test --test tui`).
"""
import glob
import re
import sys

OPEN = re.compile(r"^\s*<!-- snapshot:\s*(\S+)\s*-->\s*$")
CLOSE = "<!-- /snapshot -->"


def screen(snap_path):
    lines = open(snap_path, encoding="utf-8").read().split("\n")
    seps = [i for i, l in enumerate(lines) if l == "---"]
    body = lines[seps[1] + 1:]
    out = []
    for l in body:
        l = l.rstrip()
        if l.startswith('"') and l.endswith('"') and len(l) >= 2:
            l = l[1:-1]
        out.append(l.rstrip())
    while out and not out[0]:
        out.pop(0)
    while out and not out[-1]:
        out.pop()
    return out


def refresh(path):
    text = open(path, encoding="utf-8").read().split("\n")
    out, i, changed = [], 0, 0
    while i < len(text):
        m = OPEN.match(text[i])
        if not m:
            out.append(text[i])
            i += 1
            continue
        end = next(j for j in range(i + 1, len(text)) if text[j].strip() == CLOSE)
        new = [text[i], "```text", *screen(m.group(1)), "```", text[end]]
        changed += new != text[i:end + 1]
        out.extend(new)
        i = end + 1
    if changed:
        open(path, "w", encoding="utf-8").write("\n".join(out))
    return changed


if __name__ == "__main__":
    docs = ["README.md", *sorted(glob.glob("docs/*.md"))]
    n = sum(refresh(p) for p in docs if glob.os.path.exists(p))
    print(f"{n} capture(s) rewritten")
    sys.exit(0)
