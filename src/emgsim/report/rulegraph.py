"""Snakemake rule graphs in DOT: parsing, a canonical text form, and the layer order used by Figure 1.

Pure text processing (no plotting): :func:`parse_rulegraph` reads the subset of DOT that
``snakemake --rulegraph`` writes, :func:`canonical_rulegraph` gives a byte-stable form for
``results/paper/rulegraph.dot``, :func:`rulegraph_layers` orders the rules by dependency depth.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

import numpy as np

from emgsim.errors import EmgsimError


class RuleGraphError(EmgsimError):
    """DOT text that is not a rule graph of the subset Snakemake writes (the message names the line)."""


# ---- parsing ---------------------------------------------------


@dataclass(frozen=True)
class RuleGraph:
    """A rule graph parsed from DOT text.

    Attributes:
        labels: node id -> label (the rule name), in the DOT's order.
        edges: (source id, target id) pairs, in the DOT's order, without duplicates.
    """

    labels: dict[str, str]
    edges: tuple[tuple[str, str], ...]


_DOT_HEADER = re.compile(r"^\s*(strict\s+)?digraph\s*(\w+|\"[^\"]*\")?\s*\{\s*$")
_DOT_DEFAULTS = re.compile(r"^\s*(graph|node|edge)\s*\[.*\]\s*;?\s*$")
_DOT_NODE = re.compile(r"^\s*(\w+)\s*(\[(.*)\])?\s*;?\s*$")
_DOT_EDGE = re.compile(r"^\s*(\w+(?:\s*->\s*\w+)+)\s*(\[.*\])?\s*;?\s*$")
_DOT_LABEL = re.compile(r'\blabel\s*=\s*"((?:[^"\\]|\\.)*)"')


def parse_rulegraph(dot: str) -> RuleGraph:
    """Parse the DOT text of ``snakemake --rulegraph`` (or ``--dag``): node labels and edges.

    Understands the subset Snakemake writes: one ``digraph`` block, default-attribute lines
    (``graph[...]``, ``node[...]``, ``edge[...]``), node lines ``0[label = "all", ...];`` and edge lines
    ``1 -> 0`` (chains ``a -> b -> c`` too). Blank lines and ``//`` comments are skipped. A node without a
    ``label`` is labelled by its id (DOT semantics); ``\\n`` in a label is a line break.

    Args:
        dot: the DOT text.

    Returns:
        :class:`RuleGraph`.

    Raises:
        RuleGraphError: no ``digraph`` block, a line outside this subset (with its line number), a
            duplicate node, an edge to an undeclared node, or text after the closing brace.
    """
    if not isinstance(dot, str):
        raise RuleGraphError(f"rule graph: expected DOT text (str), got {type(dot).__name__}")
    lines = dot.splitlines()
    labels: dict[str, str] = {}
    edges: dict[tuple[str, str], None] = {}
    state = "before"
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or line.startswith("//"):
            continue
        if state == "before":
            if not _DOT_HEADER.match(line):
                raise RuleGraphError(f"rule graph: line {number}: expected 'digraph ... {{', got {line!r}")
            state = "body"
            continue
        if state == "after":
            raise RuleGraphError(f"rule graph: line {number}: text after the closing brace: {line!r}")
        if line == "}":
            state = "after"
            continue
        if _DOT_DEFAULTS.match(line):
            continue
        edge = _DOT_EDGE.match(line)
        if edge:
            ids = [s.strip() for s in edge.group(1).split("->")]
            for a, b in itertools.pairwise(ids):
                edges[(a, b)] = None
            continue
        node = _DOT_NODE.match(line)
        if node:
            node_id = node.group(1)
            if node_id in labels:
                raise RuleGraphError(f"rule graph: line {number}: node {node_id!r} declared twice")
            label = _DOT_LABEL.search(node.group(3) or "")
            text = node_id if label is None else label.group(1)
            labels[node_id] = text.replace("\\n", "\n").replace('\\"', '"')
            continue
        raise RuleGraphError(f"rule graph: line {number}: not a node, edge or attribute line: {line!r}")
    if state != "after":
        raise RuleGraphError(
            "rule graph: no complete 'digraph { ... }' block found"
            + (" (the text is empty)" if state == "before" else " (missing closing brace)")
        )
    for a, b in edges:
        for end in (a, b):
            if end not in labels:
                raise RuleGraphError(f"rule graph: edge {a} -> {b} names undeclared node {end!r}")
    return RuleGraph(labels=labels, edges=tuple(edges))


def canonical_rulegraph(dot: str) -> str:
    """A deterministic DOT text of a rule graph: nodes renumbered by rule name, edges sorted.

    Snakemake numbers the nodes of ``--rulegraph`` in set-iteration order, which may differ between runs;
    the canonical form depends only on the rules and their dependencies, so the file a rule writes is
    byte-identical for the same workflow.
    """
    graph = parse_rulegraph(dot)
    names = sorted(set(graph.labels.values()))
    number = {name: k for k, name in enumerate(names)}
    lines = ["digraph snakemake_dag {"]
    lines += [f'    {number[name]}[label = "{name}"];' for name in names]
    edges = sorted({(number[graph.labels[a]], number[graph.labels[b]]) for a, b in graph.edges})
    lines += [f"    {a} -> {b}" for a, b in edges]
    lines.append("}")
    return "\n".join(lines) + "\n"


def rulegraph_layers(graph: RuleGraph) -> list[list[str]]:
    """Layer the rule graph left to right: a node's layer is the longest path from a source to it.

    Within a layer, nodes are ordered by the mean position of their predecessors (barycentre), ties by label
    then id, so the layout depends only on the graph, not on the DOT's node numbering.

    Args:
        graph: the parsed rule graph.

    Returns:
        Layers of node ids; layer 0 holds the rules without inputs from other rules.

    Raises:
        RuleGraphError: the graph has a cycle.
    """
    preds: dict[str, list[str]] = {n: [] for n in graph.labels}
    succs: dict[str, list[str]] = {n: [] for n in graph.labels}
    for a, b in graph.edges:
        preds[b].append(a)
        succs[a].append(b)
    layer: dict[str, int] = {}
    indegree = {n: len(p) for n, p in preds.items()}
    ready = sorted((n for n, d in indegree.items() if d == 0), key=lambda n: (graph.labels[n], n))
    while ready:
        n = ready.pop(0)
        layer[n] = max((layer[p] + 1 for p in preds[n]), default=0)
        for s in succs[n]:
            indegree[s] -= 1
            if indegree[s] == 0:
                ready.append(s)
        ready.sort(key=lambda m: (graph.labels[m], m))
    if len(layer) != len(graph.labels):
        cyclic = sorted(graph.labels[n] for n in graph.labels if n not in layer)
        raise RuleGraphError(f"rule graph: the rules {cyclic} form a cycle; a rule graph must be acyclic")
    layers: list[list[str]] = [[] for _ in range(max(layer.values(), default=-1) + 1)]
    position: dict[str, float] = {}
    for k in range(len(layers)):
        members = [n for n in graph.labels if layer[n] == k]

        def key(n: str) -> tuple[float, str, str]:
            ps = [position[p] for p in preds[n]]
            return (float(np.mean(ps)) if ps else 0.0, graph.labels[n], n)

        members.sort(key=key)
        for i, n in enumerate(members):
            position[n] = float(i)
        layers[k] = members
    return layers
