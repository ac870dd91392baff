"""Lists functions longer than a limit (body lines, docstring excluded): python tools/longfuncs.py src 60."""
import ast, sys, pathlib
rows=[]
for p in pathlib.Path(sys.argv[1]).rglob("*.py"):
    tree=ast.parse(p.read_text())
    for node in ast.walk(tree):
        if isinstance(node,(ast.FunctionDef,ast.AsyncFunctionDef)):
            body=node.body
            start=body[0]
            if isinstance(start,ast.Expr) and isinstance(getattr(start,'value',None),ast.Constant) and isinstance(start.value.value,str):
                if len(body)>1: start=body[1]
                else: continue
            n=node.end_lineno-start.lineno+1
            rows.append((n,str(p),node.name,node.lineno))
rows.sort(reverse=True)
lim=int(sys.argv[2]) if len(sys.argv)>2 else 60
for r in rows:
    if r[0]>lim: print(*r)
print("total over", lim, sum(1 for r in rows if r[0]>lim))
