"""A griffe extension for the documentation build: Sphinx roles in docstrings become cross-references.

The package's docstrings are numpydoc and name other objects with Sphinx roles
(``:func:`equations```, ``:class:`~anisorotor.model.damping.Damping```, ``:mod:`.frames```), which
mkdocstrings-python would print as they are.  Each role is resolved here the way Sphinx would (a dotted
path, a name relative to the current package, or a name in the scope of the documented object, its
imports included) and becomes a mkdocs-autorefs link (``[`Damping`][anisorotor.model.damping.Damping]``)
when its target is rendered in the site; otherwise (a private module, the plotting or report modules,
an undocumented attribute, an outside library) it becomes plain code, so that ``mkdocs build --strict``
never meets a link without a target.  A ``~`` shows the last component only, as in Sphinx.

Used by mkdocs.yml (``extensions:`` of the python handler); nothing in the package imports it.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(func|meth|class|mod|attr|data|obj|exc|const):`(~?)([^`<]+?)`")

#: the modules the site renders (docs/api/*.md); a link goes only to an object rendered on one of them
RENDERED = {"anisorotor", "anisorotor.equations", "anisorotor.model.elements", "anisorotor.model.sections",
            "anisorotor.model.rotor", "anisorotor.model.options", "anisorotor.model.damping",
            "anisorotor.analysis.modal", "anisorotor.analysis.eigen_stability", "anisorotor.analysis.floquet",
            "anisorotor.analysis.stability", "anisorotor.analysis.stability_results",
            "anisorotor.numerics.scanning", "anisorotor.timedomain.simulate", "anisorotor.timedomain.pieces",
            "anisorotor.timedomain.spectral",
            "anisorotor.cases.files", "anisorotor.plotting.modal", "anisorotor.plotting.floquet",
            "anisorotor.plotting.time_domain"} | {
    f"anisorotor.equations.{m}" for m in ("assembly", "frames", "damping", "reduction", "system", "periodic",
                                          "pipeline", "protocol")}
#: pages that show the module's docstring only (``members: false``): nothing of theirs but the module
DOCSTRING_ONLY = {"anisorotor", "anisorotor.equations"}


def _lookup(root: griffe.Module, path: str):
    """The object at a dotted ``path`` in the package ``root``, aliases followed, or None."""
    if path == root.path:
        return root
    if not path.startswith(root.path + "."):
        return None
    obj = root
    for part in path[len(root.path) + 1:].split("."):
        try:
            obj = obj.final_target if obj.is_alias else obj
            obj = obj.members[part]
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    try:
        return obj.final_target if obj.is_alias else obj
    except (griffe.AliasResolutionError, griffe.CyclicAliasError):
        return None


def _candidates(obj: griffe.Object, target: str):
    """Full paths the target may mean from ``obj``, most specific first (Sphinx's order)."""
    if target.startswith("."):
        name = target.lstrip(".")
        scope = obj
        while scope is not None:
            yield f"{scope.path}.{name}"
            scope = scope.parent
        return
    yield target
    first, _, rest = target.partition(".")
    scope = obj
    while scope is not None:
        if first in scope.members:
            yield f"{scope.path}.{target}"
        if first in getattr(scope, "imports", {}):
            yield scope.imports[first] + (f".{rest}" if rest else "")
        scope = scope.parent


def _rendered(obj) -> bool:
    """Whether mkdocstrings renders ``obj`` in the site (the options of mkdocs.yml)."""
    if obj.is_module:
        return obj.path in RENDERED
    node, module = obj, obj.module
    if module.path not in RENDERED or module.path in DOCSTRING_ONLY:
        return False
    while node is not module:
        if node.name.startswith("_") or not node.docstring:
            return False
        node = node.parent
    return True


def _resolve(root: griffe.Module, obj: griffe.Object, target: str) -> str | None:
    for path in _candidates(obj, target):
        found = _lookup(root, path)
        if found is not None:
            return found.path if _rendered(found) else None
    return None


def _doc_comment(attr: griffe.Attribute) -> str | None:
    """Sphinx's doc comment of an attribute: the ``#:`` lines just above it, or one after it on its line."""
    lines = attr.module.lines if attr.lineno else []
    if not lines:
        return None
    at = attr.lineno - 1
    found = []
    i = at - 1
    while i >= 0 and lines[i].lstrip().startswith("#:"):
        found.insert(0, lines[i].lstrip()[2:].strip())
        i -= 1
    if not found and "#:" in lines[at]:
        found = [lines[at].split("#:", 1)[1].strip()]
    return "\n".join(found) or None


def _members(obj):
    for member in obj.members.values():
        if not member.is_alias:
            yield member
            yield from _members(member)


class SphinxRoles(griffe.Extension):
    """Once the package is loaded: doc comments become docstrings, then every role a link or code."""

    def on_package_loaded(self, *, pkg: griffe.Module, **kwargs) -> None:
        """The hook's name before griffe 2 (mkdocstrings-python 1.x); the rewriting is idempotent."""
        self.on_package(pkg=pkg, **kwargs)

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        objects = [pkg, *_members(pkg)]
        for obj in objects:
            if obj.is_attribute and obj.docstring is None:
                text = _doc_comment(obj)
                if text:
                    obj.docstring = griffe.Docstring(text, lineno=obj.lineno, endlineno=obj.lineno, parent=obj)
        for obj in objects:
            if obj.docstring is not None:
                obj.docstring.value = ROLE.sub(lambda m, obj=obj: self._link(pkg, obj, m), obj.docstring.value)

    @staticmethod
    def _link(root, obj, match) -> str:
        _role, tilde, target = match.groups()
        target = target.strip()
        shown = target.lstrip(".").rsplit(".", 1)[-1] if tilde else target.lstrip(".")
        path = _resolve(root, obj, target.lstrip("~"))
        return f"[`{shown}`][{path}]" if path else f"`{shown}`"
