#!/usr/bin/env python3
"""Writes docs/architecture.md from the crate-internal imports of src/ (run from the top folder)."""
import os,re,collections
top=sorted(set(os.path.splitext(f)[0] for f in os.listdir('src') if f not in('lib.rs','main.rs','cli')))
deps=collections.defaultdict(set)
files=collections.defaultdict(list)
for dp,dn,fn in os.walk('src'):
    for f in fn:
        if not f.endswith('.rs'): continue
        p=os.path.join(dp,f); rel=os.path.relpath(p,'src')
        mod=rel.split(os.sep)[0].replace('.rs','')
        if mod in('lib','main'): mod='main' if mod=='main' else mod
        if rel.startswith('cli'): mod='cli'
        files[mod].append(rel)
        src=open(p).read().split('#[cfg(test)]')[0]; src='\n'.join(re.sub(r'//.*','',l) for l in src.split('\n'))
        if f=='tests.rs': continue
        for m in re.finditer(r'crate::(\w+)',src): deps[mod].add(m.group(1))
        for m in re.finditer(r'use crate::\{([^}]*)\}',src,re.S):
            for x in re.findall(r'(?:^|,|\{)\s*(\w+)',m.group(1)): deps[mod].add(x)
        for m in re.finditer(r'ffpick::(\w+)',src): deps[mod].add(m.group(1))
for k in deps: deps[k]=sorted(d for d in deps[k] if d in top and d!=k)
def doc(mod,cands=None):
    for cand in (cands or ['src/%s.rs'%mod,'src/%s/mod.rs'%mod]):
        if os.path.exists(cand):
            lines=[]
            for l in open(cand):
                if l.startswith('//!'): lines.append(l[3:].strip())
                elif lines: break
            t=' '.join(lines); t=re.sub(r'\[(`[^`]+`)\](\([^)]*\))?',r'\1',t); t=re.split(r'(?<!Eqs)(?<!Eq)(?<!Fig)(?<!e\.g)\. |  - |:  ',t)[0]; t=re.sub(r'\s+and$',' …',t); return t.rstrip('.:')
    return ''
import graphlib
ts=graphlib.TopologicalSorter({m:set(deps.get(m,[])) for m in top})
order=list(ts.static_order())
level={}
for m in order: level[m]=1+max([level[d] for d in deps.get(m,[])],default=-1)
import sys
out=open('docs/architecture.md','w')
commit=os.popen('git rev-parse --short HEAD').read().strip()
out.write('''# Architecture

The library (`src/lib.rs`) and the binary (`src/main.rs`, `src/cli/`). The layers below are the
imports as they really are: each module is listed with the crate modules its non-test code names
(`crate::…` paths and `use crate::{…}` lists, test modules left out), and a module's level is one
more than the highest level it uses, so every module uses only modules of lower levels. There are no
import cycles (`python3 /work/shared/tools/modcycles.py src` prints 0 cycles). Derived from the
sources at commit %s; the one-line descriptions are the first sentence of each module's doc
(regenerate with `python3 docs/tools/architecture.py`).

Rules the layers keep: the pure core (`pose`, `rng`, `hashing`, `sync`, `trapezoid`, `profile`,
`sensor`, `control`, `grasp`, `trace`, `counting`, `motion`, `safety`, `movestop`, `estimate`,
`pipeline`, `campaign`) has no terminal, serial, network or physics; rigs sit behind the small traits of `rig` (level 1), so one pipeline
drives the simulation (`sim`), the COBOTTA (`hw`) and the tests; `rigs` opens the profile's rig
behind `safety::Guarded`; the CLI and the TUI are thin front-ends over `app`.

| level | module | uses | what |
|---|---|---|---|
''' % commit)
for m in sorted(top,key=lambda m:(level[m],m)):
    out.write('| %d | `%s` | %s | %s |\n'%(level[m],m,', '.join('`%s`'%d for d in deps.get(m,[])) or '–',doc(m).replace('|','\\|')))
cl=sorted(deps['cli'])
out.write('| %d | `cli` (binary) | %s | %s |\n'%(1+max(level[d] for d in cl),', '.join('`%s`'%d for d in cl),doc('cli').replace('|','\\|') or 'one file per subcommand'))
out.write('\n## Every file\n\nThe first sentence of each file\'s module doc, by folder.\n\n| file | what |\n|---|---|\n')
for dp,dn,fn in sorted(os.walk('src')):
    dn.sort()
    for f in sorted(fn):
        if f.endswith('.rs') and dp!='src':
            p=os.path.join(dp,f)
            out.write('| `%s` | %s |\n'%(os.path.relpath(p,'src'),doc(None,[p]).replace('|','\\|') or '–'))
out.write('''
## Tests

Integration tests are grouped into binaries by area — `tests/sim/`, `tests/pipeline/`, `tests/tui/`,
`tests/cobotta/`, `tests/cli/` — each a `main.rs` listing its modules, plus
`tests/capture_same_bytes.rs`, which sets an environment variable and so keeps its own process.
Shared helpers: `tests/common/` (the staged move-and-stop, the virtual COBOTTA start-up, a fake rig,
the pile rig without physics, the seating experiment) and `tests/tui_common/`. Run one area with
e.g. `cargo test --test pipeline`, one module with `cargo test --test cobotta cobotta_virtual::`.
''')
