#!/usr/bin/env python3
"""Lists the longest function bodies in C++ sources (a size check, not a parser).

The tree's style puts namespace contents at column 0, so a function definition is a block whose
opening line starts at column 0 and whose closing brace is a `}` at column 0; namespaces, classes,
structs, enums and initialiser lists are skipped. Member functions defined inside a class body are
measured by their indentation the same way. Comments and string contents are stripped first, so
braces in them do not count.

  tools/function_lengths.py [--max N] [PATHS...]   # default: src/, N = 100; exit 1 if any is longer
"""
import argparse
import pathlib
import re
import sys

SKIP = re.compile(r"^\s*(namespace|class|struct|enum|union|extern\s+\"C\")\b|=\s*\{?\s*$")


def strip(text: str) -> str:
    """Removes comments, string and character literals, keeping line breaks."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            end = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path: pathlib.Path):
    """Yields (first line, length in lines, header text) of each function body in a file."""
    lines = strip(path.read_text(errors="replace")).split("\n")
    stack = []  # (line index, is_function)
    for idx, line in enumerate(lines):
        for col, ch in enumerate(line):
            if ch == "{":
                head = idx
                # The header is the text since the previous statement end, up to this brace.
                text = line[:col]
                back = idx
                while back > 0 and not re.search(r"[;{}]\s*$", lines[back - 1]) and idx - back < 8:
                    back -= 1
                    text = lines[back] + " " + text
                head = back
                is_fn = bool(re.search(r"\)\s*(const|noexcept|override|final|->\s*[\w:<>,\s*&]+|\s)*$", text)) \
                    and not SKIP.search(text) and not re.search(r"\b(if|for|while|switch|catch)\s*\(", text.split("(")[0] + "(")
                if is_fn and not any(f for _, f, _ in stack):
                    stack.append((head, True, text.strip()))
                else:
                    stack.append((head, False, ""))
            elif ch == "}" and stack:
                head, is_fn, text = stack.pop()
                if is_fn:
                    yield head + 1, idx - head + 1, text


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max", type=int, default=100)
    ap.add_argument("--top", type=int, default=10, help="also list the N longest")
    ap.add_argument("paths", nargs="*", default=["src"])
    args = ap.parse_args()
    found = []
    for p in args.paths:
        root = pathlib.Path(p)
        files = [root] if root.is_file() else sorted(root.rglob("*.[ch]pp"))
        for f in files:
            for line, length, text in functions(f):
                found.append((length, f"{f}:{line}", re.sub(r"\s+", " ", text)[-90:]))
    found.sort(reverse=True)
    for length, where, text in found[: args.top]:
        print(f"{length:5d}  {where}  {text}")
    over = [x for x in found if x[0] > args.max]
    print(f"{len(found)} functions, {len(over)} over {args.max} lines", file=sys.stderr)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
