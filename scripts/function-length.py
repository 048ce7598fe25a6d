#!/usr/bin/env python3
"""Lists the functions of lib/ longer than LIMIT lines (default 80; issue 16): every top-level or member
function body, lambdas counted in the function that holds them. Exit 1 when one is longer and not in
ALLOWED below with the reason it stays. A brace counter over the source with comments and strings
removed, not a C++ parser: good enough for this code base's style (clang-format'ed).
  python3 scripts/function-length.py [LIMIT] [FILE...]"""
import re
import subprocess
import sys

# file:function-name substring -> why it may stay longer (say so in the note too)
ALLOWED = {
}


def functions(path):
    src = open(path, encoding="utf-8").read()
    s = re.sub(r"//[^\n]*", "", src)
    s = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), s, flags=re.S)
    s = re.sub(r'R"\((.*?)\)"', lambda m: '""' + "\n" * m.group(0).count("\n"), s, flags=re.S)
    s = re.sub(r'"(\\.|[^"\\\n])*"', '""', s)
    s = re.sub(r"'(\\.|[^'\\\n])*'", "''", s)
    stack, buf, out = [], "", []
    for ln, line in enumerate(s.split("\n"), 1):
        for ch in line:
            if ch == "{":
                head = buf.strip()
                kind = "block"
                if re.search(r"\bnamespace\b[^;{}]*$", head) or head.endswith('extern ""'):
                    kind = "ns"
                elif re.search(r"\b(class|struct|union|enum)\b[^;{}()]*$", head):
                    kind = "class"
                elif re.search(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->\s*[\w:<>]+)?\s*$", head) or re.search(
                        r"\)\s*:\s*[^;{}]*$", head):
                    kind = "fn"
                if kind == "fn" and any(k in ("fn", "lambda") for k, _, _ in stack):
                    kind = "lambda"
                stack.append((kind, ln, head))
                buf = ""
            elif ch == "}":
                if stack:
                    kind, l0, head = stack.pop()
                    if kind == "fn":
                        m = re.search(r"([\w:~]+)\s*\([^()]*(\([^()]*\)[^()]*)*\)[^()]*$", head)
                        out.append((ln - l0 + 1, l0, m.group(1) if m else head[-60:]))
                buf = ""
            elif ch == ";":
                buf = ""
            else:
                buf += ch
        buf += " "
    return out


def main():
    args = sys.argv[1:]
    limit = int(args.pop(0)) if args and args[0].isdigit() else 80
    files = args or [f for f in subprocess.check_output(["git", "ls-files", "lib"]).decode().split() if f.endswith((".cpp", ".hpp"))]
    bad = 0
    for f in files:
        for n, l0, name in sorted(functions(f), reverse=True):
            if n <= limit:
                continue
            why = next((w for k, w in ALLOWED.items() if k == f + ":" + name), None)
            print(f"function-length: {f}:{l0}: {name}: {n} lines" + (f" (allowed: {why})" if why else ""))
            bad += why is None
    if bad:
        print(f"function-length: {bad} function(s) over {limit} lines (split them, or name them in ALLOWED with the reason)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
