#!/usr/bin/python3
"""Copies the marked source regions into a document's code blocks.

  scripts/sync_doc_code.py docs/adding_a_factor.md

Every ```cpp block of the document that follows a line
<!-- code: PATH#NAME --> is replaced by the lines between the two
"// [docs:NAME]" lines of PATH (relative to the repository). The test
DocsCode.AddingAFactorBlocksAreTheCompiledSources (tests/extension/) checks
that they agree. Exit status 1 when a marker or region is missing.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARKER = re.compile(r"^<!-- code: ([^#]+)#([A-Za-z0-9_]+) -->$")


def region(path, name):
    with open(os.path.join(ROOT, path)) as f:
        lines = f.read().split("\n")
    at = [i for i, l in enumerate(lines) if "// [docs:%s]" % name in l]
    if len(at) != 2:
        sys.exit("%s: expected 2 lines with // [docs:%s], found %d" % (path, name, len(at)))
    return lines[at[0] + 1:at[1]]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    doc = sys.argv[1]
    with open(doc) as f:
        lines = f.read().split("\n")
    out, i = [], 0
    while i < len(lines):
        out.append(lines[i])
        m = MARKER.match(lines[i])
        if m and i + 1 < len(lines) and lines[i + 1] == "```cpp":
            out.append("```cpp")
            out.extend(region(m.group(1), m.group(2)))
            j = i + 2
            while j < len(lines) and lines[j] != "```":
                j += 1
            if j == len(lines):
                sys.exit("%s: line %d: block not closed" % (doc, i + 2))
            out.append("```")
            i = j + 1
            continue
        i += 1
    with open(doc, "w") as f:
        f.write("\n".join(out))


if __name__ == "__main__":
    main()
