#!/usr/bin/env python3
"""Lists the longest function bodies in C++ files (lines from the opening to the closing brace).

    tools/dev/function_lengths.py [--over N] FILE_OR_DIR...

A rough reader (braces outside strings and comments; a body is a '{' following ')' or 'const'
or 'override' at namespace or class level), enough to keep the process shells short: the
architecture rule (docs/ARCHITECTURE.md) caps the functions of common/, mission/ and launch/ at 60 lines.
"""
import argparse, os, re, sys


def strip(src):
    # Blank out comments, strings and chars, keeping newlines.
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith('//', i):
            j = src.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i)); i = j
        elif src.startswith('/*', i):
            j = src.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif src.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', src[i:])
            end = ')' + (m.group(1) if m else '') + '"'
            j = src.find(end, i)
            j = n if j < 0 else j + len(end)
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif c in '"\'':
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == '\\' else 1
            out.append(' ' * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return ''.join(out)


def functions(path):
    src = strip(open(path, encoding='utf-8', errors='replace').read())
    res, stack = [], []  # stack of (kind, start_index, name)
    for m in re.finditer(r'[{}]', src):
        i = m.start()
        if src[i] == '{':
            before = src[max(0, i - 300):i]
            head = before.rstrip()
            in_function = any(k == 'f' for k, _, _ in stack)
            is_fn = not in_function and re.search(r'(\)|\bconst|\boverride|\bnoexcept|\)\s*->\s*[\w:<>, ]+)\s*$', head) \
                and not re.search(r'\b(if|for|while|switch|catch)\s*\([^;{}]*\)\s*$', head) \
                and not re.search(r'=\s*\[[^\]]*\]\s*\([^)]*\)\s*(mutable\s*)?$', head)
            name = ''
            if is_fn:
                hm = re.search(r'([~\w:]+(?:<[^<>]*>)?)\s*\([^;{}]*\)[^;{}()]*$', head)
                name = hm.group(1) if hm else '?'
            stack.append(('f' if is_fn else 'b', i, name))
        elif stack:
            kind, start, name = stack.pop()
            if kind == 'f':
                a = src.count('\n', 0, start) + 1
                b = src.count('\n', 0, i) + 1
                res.append((b - a + 1, name, a))
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--over', type=int, default=0, help='list only functions longer than this')
    ap.add_argument('--top', type=int, default=15)
    ap.add_argument('paths', nargs='+')
    a = ap.parse_args()
    rows = []
    for p in a.paths:
        files = [p] if os.path.isfile(p) else [os.path.join(d, f) for d, _, fs in os.walk(p) for f in fs if f.endswith(('.cpp', '.hpp'))]
        for f in sorted(files):
            rows += [(n, name, f, line) for n, name, line in functions(f)]
    rows.sort(reverse=True)
    shown = [r for r in rows if r[0] > a.over][: a.top if not a.over else None]
    for n, name, f, line in shown:
        print(f'{n:5d}  {name}  {f}:{line}')
    if a.over:
        return 1 if shown else 0
    return 0


if __name__ == '__main__':
    sys.exit(main())
