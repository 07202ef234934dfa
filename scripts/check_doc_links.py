#!/usr/bin/env python3
"""Checks the repository's cross-references: every relative link and image of every Markdown
file points at a file that exists and, with a #fragment into a Markdown file, at one of its
headings (GitHub's anchors); and every docs/*.md path named in a source, script or case file
exists. Prints each broken reference as file:line and exits 1 if there is one.

    python3 scripts/check_doc_links.py [REPO_ROOT]

Standard library only: any python3 runs it, with or without numpy.
"""
import functools
import os
import re
import sys

SKIP_DIRS = {".git"}  # and every build* folder (build trees)
SOURCE_SUFFIXES = (".cpp", ".hpp", ".py", ".json", ".sh", ".txt", ".md")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(([^()\s]+)(?:\s+\"[^\"]*\")?\)")
DOCS_PATH = re.compile(r"(?<![\w/.])docs/[\w./-]+?\.md\b")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")


def repository_files(root):
    for directory, subdirs, files in os.walk(root):
        subdirs[:] = sorted(d for d in subdirs if d not in SKIP_DIRS and not d.startswith("build"))
        for name in sorted(files):
            yield os.path.join(directory, name)


def slug(heading):
    """GitHub's anchor of a heading: the rendered text, lower case, punctuation dropped
    (letters, digits, '_', '-' and spaces kept), spaces to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links and images: their text
    text = text.lower()
    text = re.sub(r"[^\w\- ]", "", text, flags=re.UNICODE)
    return text.replace(" ", "-")


@functools.lru_cache(maxsize=None)
def anchors_of(path):
    """The anchors of a Markdown file's headings (a repeated heading gets -1, -2, ...)."""
    seen, anchors, fenced = {}, set(), False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if FENCE.match(line):
                fenced = not fenced
                continue
            m = None if fenced else HEADING.match(line)
            if not m:
                continue
            base = slug(m.group(2))
            n = seen.get(base, 0)
            anchors.add(base if n == 0 else f"{base}-{n}")
            seen[base] = n + 1
    return frozenset(anchors)


def check_markdown(path, root, problems):
    fenced = False
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if FENCE.match(line):
                fenced = not fenced
                continue
            if fenced:
                continue
            for m in LINK.finditer(re.sub(r"`[^`]*`", "", line)):
                target = m.group(1)
                if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                    continue
                file_part, _, fragment = target.partition("#")
                resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
                where = f"{os.path.relpath(path, root)}:{number}"
                if not os.path.exists(resolved):
                    problems.append(f"{where}: {target}: no such file")
                elif fragment and resolved.endswith(".md") and fragment not in anchors_of(resolved):
                    problems.append(f"{where}: {target}: no heading with this anchor")


def check_docs_paths(path, root, problems):
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            for m in DOCS_PATH.finditer(line):
                if not os.path.exists(os.path.join(root, m.group(0))):
                    problems.append(f"{os.path.relpath(path, root)}:{number}: {m.group(0)}: no such file")


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    problems = []
    for path in repository_files(root):
        if path.endswith(".md"):
            check_markdown(path, root, problems)
        if path.endswith(SOURCE_SUFFIXES):
            check_docs_paths(path, root, problems)
    for p in problems:
        print(p)
    print(f"{len(problems)} broken reference(s)" if problems else "every reference resolves")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
