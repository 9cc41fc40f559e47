#!/usr/bin/env python3
"""Fails when a folder of the library includes a folder at its own level or
above. The levels are written once, in docs/architecture.md, in the table
under "## Layers": one row per level, top first, folders in backquotes, and
"(planned" right after a folder that does not exist yet. Every folder of
src/ (and shaders_c/) must have a row, so a new folder has to be placed.

Usage: check_layers.py [PROJECT_ROOT]"""
import os
import re
import sys

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..')
doc = open(os.path.join(root, 'docs', 'architecture.md'), encoding='utf-8').read()
section = re.search(r'^## Layers\n(.*?)(?=^## )', doc, re.S | re.M)
if not section:
    sys.exit('docs/architecture.md has no "## Layers" section')

# Rows of the table, top first: level = number of rows below.
rows = []
for line in section.group(1).splitlines():
    if not line.startswith('|') or set(line) <= set('|-: '):
        continue
    cells = [c.strip() for c in line.strip('|').split('|')]
    folders = re.findall(r'`([a-z_]+)/`( \(planned)?', cells[0])
    if folders:
        rows.append(folders)
level, planned = {}, set()
for i, folders in enumerate(rows):
    for f, is_planned in folders:
        level[f] = len(rows) - i
        if is_planned:
            planned.add(f)

src = os.path.join(root, 'src')
folders = {d: os.path.join(src, d) for d in os.listdir(src) if os.path.isdir(os.path.join(src, d))}
folders['shaders_c'] = os.path.join(root, 'shaders_c')
problems = []
for f in sorted(folders):
    if f not in level:
        problems.append('src/%s/ has no row in the layers table of docs/architecture.md' % f)
    elif f in planned:
        problems.append('%s/ exists but its row in docs/architecture.md still says "planned"' % f)
for f in sorted(level):
    if f not in folders and f not in planned:
        problems.append('docs/architecture.md lists %s/, which does not exist (mark it "planned")' % f)

include = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
for f, path in sorted(folders.items()):
    for d, _, names in os.walk(path):
        for name in sorted(names):
            if not name.endswith(('.c', '.h')):
                continue
            file = os.path.join(d, name)
            rel = os.path.relpath(file, root)
            for n, line in enumerate(open(file, encoding='utf-8', errors='replace'), 1):
                m = include.match(line)
                if not m:
                    continue
                target = m.group(1)
                head = target.split('/')[0] if '/' in target else f
                if head == 'coil' or head == f:
                    continue  # the public headers, or the folder's own
                if f == 'shaders_c':
                    problems.append('%s:%d: shaders_c/ includes "%s": the built-in shaders use only coil/'
                                    % (rel, n, target))
                    continue
                if head not in level:
                    continue  # not a folder of the library (a system or generated header)
                if f in level and level[head] >= level[f]:
                    problems.append('%s:%d: %s/ (level %d) includes "%s" from %s/ (level %d): a folder may '
                                    'include only folders below it' % (rel, n, f, level[f], target, head, level[head]))

for path in sorted(os.listdir(os.path.join(root, 'include', 'coil'))):
    for n, line in enumerate(open(os.path.join(root, 'include', 'coil', path), encoding='utf-8'), 1):
        m = include.match(line)
        if m and '/' in m.group(1):
            problems.append('include/coil/%s:%d: the public headers include only each other' % (path, n))

for p in problems:
    print(p)
print('%d folders on %d levels, %d problems' % (len(folders), len(rows), len(problems)))
sys.exit(1 if problems else 0)
