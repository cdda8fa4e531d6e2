"""The test command's size check: functions longer than N lines (default 80) in rust/*/src,
rust/*/examples, python/, training/ and examples/ (Python by ast; Rust by brace matching from each
`fn` line, comments and strings ignored roughly; unit-test modules at the end of a file skipped).
Prints the longest; exits 1 if any. Run from the repository root."""

import ast
import glob
import re
import sys

N = int(sys.argv[1]) if len(sys.argv) > 1 else 80
PYTHON = ["python/**/*.py", "training/**/*.py", "examples/**/*.py"]
RUST = ["rust/*/src/**/*.rs", "rust/*/examples/**/*.rs"]
long = []
for p in sorted(f for g in PYTHON for f in glob.glob(g, recursive=True)):
    tree = ast.parse(open(p).read())
    for n in ast.walk(tree):
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
            ln = n.end_lineno - n.lineno + 1
            if ln > N:
                long.append((ln, f"{p}:{n.lineno} {n.name}"))
fn = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)")
for p in sorted(f for g in RUST for f in glob.glob(g, recursive=True)):
    lines = open(p).read().splitlines()
    i = 0
    while i < len(lines):
        if re.match(r"\s*#\[cfg\(test\)\]", lines[i]):
            break  # unit-test modules sit at the end of a file by convention
        m = fn.match(lines[i])
        if m and "{" in "".join(lines[i : i + 6]):
            depth, j, started = 0, i, False
            while j < len(lines):
                code = re.sub(r"//.*", "", re.sub(r'"([^"\\]|\\.)*"', '""', lines[j]))
                depth += code.count("{") - code.count("}")
                started = started or "{" in code
                if started and depth <= 0:
                    break
                if not started and code.rstrip().endswith(";"):
                    break
                j += 1
            ln = j - i + 1
            if started and ln > N:
                long.append((ln, f"{p}:{i + 1} {m.group(6)}"))
        i += 1
long.sort(reverse=True)
for ln, where in long:
    print(f"{ln:4d} {where}")
print(f"{'ok' if not long else 'short'}: {len(long)} functions over {N} lines")
sys.exit(0 if not long else 1)
