"""Follow one command through the package: the functions it enters, module by module.

``python tools/walk.py [ARGS...]`` runs ``anisorotor ARGS`` (default: ``stability flexible3-mu03 --from 26 --to
261``) under a profiler that records each call from one package function into another down to ``--depth``
(6; counted in package frames from the command's own function) and prints, over the calls in the order they
are first made:

* function stops: the distinct package functions entered;
* module hops: calls whose callee lives in another module than its caller;
* returns: those hops into a module the walk had already left once (the maze's back-and-forth).

The numbers describe the code's shape, not its speed; the redesign compares them before and after.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys


def walk(argv: list[str], depth: int) -> dict:
    from anisorotor.cli import main

    stack: list[tuple[str, str]] = []
    seen: set[tuple[str, str]] = set()
    order: list[tuple[tuple[str, str] | None, tuple[str, str]]] = []

    def prof(frame, event, arg):
        if event not in ("call", "return"):
            return
        mod = frame.f_globals.get("__name__", "")
        if not mod.startswith("anisorotor") or mod == "anisorotor.cli" and frame.f_code.co_name == "main":
            return
        key = (mod, frame.f_code.co_qualname if hasattr(frame.f_code, "co_qualname") else frame.f_code.co_name)
        if "<" in key[1].rsplit(".", 1)[-1] or "__create_fn__" in key[1] or not frame.f_code.co_flags & 0x1:
            return  # comprehensions, lambdas, generator expressions (part of their function); dataclass methods;
            # class bodies, which run at import (not CO_OPTIMIZED: no function's code)
        if event == "call":
            if len(stack) < depth and key not in seen:
                seen.add(key)
                order.append((stack[-1] if stack else None, key))
            stack.append(key)
        elif stack and stack[-1] == key:
            stack.pop()

    with contextlib.redirect_stdout(io.StringIO()):
        sys.setprofile(prof)
        try:
            main(argv)
        finally:
            sys.setprofile(None)
    hops, back, left = 0, 0, set()
    path = []
    for caller, callee in order:
        if caller is not None and caller[0] != callee[0]:
            hops += 1
            if callee[0] in left:
                back += 1
            left.add(caller[0])
        path.append(callee)
    return {"stops": len(order), "hops": hops, "returns": back, "modules": len({m for m, _ in path}),
            "path": path}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--depth", type=int, default=6)
    ap.add_argument("--list", action="store_true", help="print every stop")
    ns, rest = ap.parse_known_args()
    argv = rest or ["stability", "flexible3-mu03", "--from", "26", "--to", "261"]
    res = walk(argv, ns.depth)
    if ns.list:
        for m, f in res["path"]:
            print(f"  {m}.{f}")
    print(f"anisorotor {' '.join(argv)}: {res['stops']} function stops, {res['hops']} module hops, "
          f"{res['returns']} returns to a module already left, over {res['modules']} modules (depth {ns.depth})")
