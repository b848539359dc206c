"""GraphPlan (Blum & Furst 1997): step-optimal parallel plans for a grounded STRIPS task.

The planning graph alternates proposition and action levels, with no-ops, and keeps
proposition mutexes (inconsistent support) and action mutexes (interference, competing needs).
It grows until the goals appear pairwise non-mutex, then a backward search picks, level by
level, a set of pairwise non-mutex achievers for the current goal set. Failed goal sets are
memoised per level (nogoods); they stay valid when the graph grows, so later stages reuse them.
The problem is reported unsolvable when the graph has levelled off and either the goals are
not all present and non-mutex there, or the number of nogoods at the levelled-off level stops
changing between two stages (Blum & Furst's termination test).

Speed: proposition sets, mutexes and supports are bitsets held in Python ints. The search
chooses the most constrained goal first (fewest non-excluded achievers, with forward checking)
and tries its no-op before real actions, real actions in canonical (sorted) order.
Interchangeable objects (the balls of gripper) are detected by checking that swapping them
maps the initial state, the goal and every ground action onto themselves; nogoods are then
stored in a canonical form under those permutations. This only prunes goal sets already known
to fail, so the plan found is the same with or without it.

Determinism: every choice follows fact and action indices, which follow sorted atom and action
names; no set or dict iteration order depends on hashing. Every robot computes the same plan.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

from pgswarm.planning.atoms import Action, Atom
from pgswarm.planning.errors import PlanningError, UnsolvableError
from pgswarm.planning.grounding import GroundAction, Task
from pgswarm.planning.plan import ParallelPlan, Step

__all__ = ["graphplan", "symmetry_classes"]

_FactKey = tuple[bool, str, tuple[str, ...]]


def _bits(x: int) -> Iterator[int]:
    """Indices of the set bits of x, ascending."""
    while x:
        low = x & -x
        yield low.bit_length() - 1
        x ^= low


class _Encoding:
    """Integer encoding of a Task: facts (atoms and complements of negated atoms) and actions.

    Action ids 0..A-1 are the task's actions in order; id A+f is the no-op of fact f.
    """

    def __init__(self, task: Task):
        self.task = task
        negated = sorted({a for ga in task.actions for a in ga.pre_neg} | set(task.goal_neg))
        self.keys: list[_FactKey] = [(False, a.predicate, a.args) for a in task.facts]
        self.keys += [(True, a.predicate, a.args) for a in negated]
        self.index: dict[_FactKey, int] = {k: i for i, k in enumerate(self.keys)}
        pos = {a: i for i, a in enumerate(task.facts)}
        neg = {a: len(task.facts) + j for j, a in enumerate(negated)}
        F = self.F = len(self.keys)
        A = self.A = len(task.actions)
        self.N = A + F

        def mask(atoms: frozenset[Atom], table: dict[Atom, int]) -> int:
            m = 0
            for a in atoms:
                i = table.get(a)
                if i is not None:
                    m |= 1 << i
            return m

        self.pre: list[int] = []
        self.add: list[int] = []
        self.dele: list[int] = []
        self.missing_pre: list[bool] = []
        for ga in task.actions:
            self.missing_pre.append(any(a not in pos for a in ga.pre_pos))
            self.pre.append(mask(ga.pre_pos, pos) | mask(ga.pre_neg, neg))
            self.add.append(mask(ga.add, pos) | mask(ga.delete, neg))
            # Interference counts an atom deleted and re-added as deleted (a lock atom).
            self.dele.append(mask(ga.deletes_all, pos) | mask(ga.add, neg))
        for f in range(F):
            self.pre.append(1 << f)
            self.add.append(1 << f)
            self.dele.append(0)
        self.cost = [ga.cost for ga in task.actions] + [0.0] * F
        self.has_costs = task.has_costs and any(c > 0 for c in self.cost)
        self.pre_bits = [list(_bits(p)) for p in self.pre]
        self.init = mask(task.initial, pos) | sum(
            1 << i for a, i in neg.items() if a not in task.initial
        )
        self.goal_missing = sorted(a for a in task.goal_pos if a not in pos)
        self.goal = mask(task.goal_pos, pos) | mask(task.goal_neg, neg)
        self.pre_users = [0] * F
        self.adders = [0] * F
        self.deleters = [0] * F
        for a in range(self.N):
            bit = 1 << a
            for f in self.pre_bits[a]:
                self.pre_users[f] |= bit
            for f in _bits(self.add[a]):
                self.adders[f] |= bit
            for f in _bits(self.dele[a]):
                self.deleters[f] |= bit
        self.interferes = [0] * self.N
        for a in range(self.N):
            m = 0
            for f in _bits(self.dele[a]):
                m |= self.pre_users[f] | self.adders[f]
            for f in _bits(self.pre[a] | self.add[a]):
                m |= self.deleters[f]
            self.interferes[a] = m

    def describe(self, f: int) -> str:
        neg, pred, args = self.keys[f]
        text = "(" + " ".join((pred, *args)) + ")"
        return f"(not {text})" if neg else text


class _Graph:
    """The planning graph, grown one level at a time; copies itself once levelled off."""

    def __init__(self, enc: _Encoding):
        self.enc = enc
        self.props: list[int] = [enc.init]
        self.pmutex: list[list[int]] = [[0] * enc.F]
        self.acts: list[int] = []
        self.amutex: list[list[int]] = []
        self.ach: list[list[int]] = []
        self.levelled: int | None = None

    def extend(self) -> None:
        """Add action level k and proposition level k+1 (k = current last level)."""
        enc = self.enc
        k = len(self.props) - 1
        if self.levelled is not None:
            self.acts.append(self.acts[-1])
            self.amutex.append(self.amutex[-1])
            self.ach.append(self.ach[-1])
            self.props.append(self.props[-1])
            self.pmutex.append(self.pmutex[-1])
            return
        P, M = self.props[k], self.pmutex[k]
        A, F = enc.A, enc.F
        actmask = 0
        for a in range(A):
            p = enc.pre[a]
            if p & ~P or enc.missing_pre[a]:
                continue
            if all(not (M[f] & p) for f in enc.pre_bits[a]):
                actmask |= 1 << a
        actmask |= P << A  # the no-ops of present facts
        mneed = [0] * F
        for f in _bits(P):
            u = 0
            for q in _bits(M[f]):
                u |= enc.pre_users[q]
            mneed[f] = u
        amut = [0] * enc.N
        for a in _bits(actmask):
            m = enc.interferes[a]
            for f in enc.pre_bits[a]:
                m |= mneed[f]
            amut[a] = m & actmask & ~(1 << a)
        newP = 0
        for a in _bits(actmask):
            newP |= enc.add[a]
        ach = [0] * F
        common = [0] * F
        flist = list(_bits(newP))
        for f in flist:
            support = enc.adders[f] & actmask
            ach[f] = support
            c = actmask
            for a in _bits(support):
                c &= amut[a]
                if not c:
                    break
            common[f] = c
        newM = [0] * F
        for i, f in enumerate(flist):
            cf = common[f]
            if not cf:
                continue
            for q in flist[i + 1 :]:
                if not (ach[q] & ~cf):
                    newM[f] |= 1 << q
                    newM[q] |= 1 << f
        self.acts.append(actmask)
        self.amutex.append(amut)
        self.ach.append(ach)
        self.props.append(newP)
        self.pmutex.append(newM)
        if newP == P and newM == M:
            self.levelled = k

    def goal_state(self, k: int, goal: int) -> tuple[list[int], tuple[int, int] | None]:
        """Goal facts absent at level k, and one mutex goal pair there (or None)."""
        P, M = self.props[k], self.pmutex[k]
        absent = list(_bits(goal & ~P))
        for f in _bits(goal & P):
            clash = M[f] & goal
            if clash:
                return absent, (f, next(_bits(clash)))
        return absent, None


def _signature(task: Task, obj: str) -> tuple[tuple[str, str, int], ...]:
    out = []
    for tag, atoms in (("i", task.initial), ("g", task.goal_pos), ("n", task.goal_neg)):
        for a in atoms:
            for pos, x in enumerate(a.args):
                if x == obj:
                    out.append((tag, a.predicate, pos))
    return tuple(sorted(out))


def _mentions(ga: GroundAction, o1: str, o2: str) -> bool:
    """Whether an atom of ``ga`` names o1 or o2 (a domain constant in the schema's atoms)."""
    return any(
        o1 in a.args or o2 in a.args
        for atoms in (ga.pre_pos, ga.pre_neg, ga.add, ga.delete, ga.readd)
        for a in atoms
    )


def _swap_is_automorphism(task: Task, o1: str, o2: str) -> bool:
    def sw(args: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(o2 if x == o1 else o1 if x == o2 else x for x in args)

    def sw_atoms(atoms: frozenset[Atom]) -> frozenset[Atom]:
        return frozenset(Atom(a.predicate, sw(a.args)) for a in atoms)

    if sw_atoms(task.goal_pos) != task.goal_pos or sw_atoms(task.goal_neg) != task.goal_neg:
        return False
    if sw_atoms(task.initial) != task.initial:
        return False
    for ga in task.actions:
        if o1 not in ga.args and o2 not in ga.args and not _mentions(ga, o1, o2):
            continue
        image = task.action(Action(ga.name, sw(ga.args)))
        if image is None:
            return False
        if (
            image.pre_pos != sw_atoms(ga.pre_pos)
            or image.pre_neg != sw_atoms(ga.pre_neg)
            or image.add != sw_atoms(ga.add)
            or image.delete != sw_atoms(ga.delete)
            or image.readd != sw_atoms(ga.readd)
            or image.cost != ga.cost
        ):
            return False
    return True


def symmetry_classes(task: Task) -> list[list[str]]:
    """Classes (size >= 2, sorted) of objects any permutation of which maps the task onto itself.

    An object swap is accepted only when it maps the initial state, the goal and every ground
    action (with its precondition and effects) onto themselves, so the classes are sound.
    """
    objects = sorted(
        {x for a in task.facts for x in a.args}
        | {x for ga in task.actions for x in ga.args}
        | {x for a in task.goal_pos | task.goal_neg for x in a.args}
    )
    groups: dict[tuple[tuple[str, str, int], ...], list[str]] = {}
    for o in objects:
        groups.setdefault(_signature(task, o), []).append(o)
    classes: list[list[str]] = []
    for sig in sorted(groups):
        members = groups[sig]
        if len(members) < 2:
            continue
        found: list[list[str]] = []
        for o in members:
            for cls in found:
                if _swap_is_automorphism(task, cls[0], o):
                    cls.append(o)
                    break
            else:
                found.append([o])
        classes.extend(c for c in found if len(c) > 1)
    return sorted(classes)


class _Canon:
    """Maps a goal set to a canonical representative of its orbit under the symmetry classes."""

    def __init__(self, enc: _Encoding, classes: list[list[str]]):
        self.enc = enc
        self.classes = classes
        where = {o: (c, k) for c, objs in enumerate(classes) for k, o in enumerate(objs)}
        templates: dict[_FactKey, int] = {}
        self.occ: list[list[list[tuple[int, int]]]] = [[[] for _ in range(enc.F)] for _ in classes]
        self.class_mask = [0] * len(classes)
        for f, (neg, pred, args) in enumerate(enc.keys):
            for o in dict.fromkeys(args):
                if o not in where:
                    continue
                c, k = where[o]
                t = (neg, pred, tuple("*" if x == o else x for x in args))
                tid = templates.setdefault(t, len(templates))
                self.occ[c][f].append((k, tid))
                self.class_mask[c] |= 1 << f

    def __call__(self, goals: int) -> int:
        enc = self.enc
        for c, objs in enumerate(self.classes):
            touched = goals & self.class_mask[c]
            if not touched:
                continue
            occ = self.occ[c]
            prof: list[list[int]] = [[] for _ in objs]
            for f in _bits(touched):
                for k, tid in occ[f]:
                    prof[k].append(tid)
            for p in prof:
                p.sort()
            order = sorted(range(len(objs)), key=lambda k: (prof[k], k))
            mapping = {objs[order[i]]: objs[i] for i in range(len(objs)) if order[i] != i}
            if not mapping:
                continue
            image = goals & ~touched
            for f in _bits(touched):
                neg, pred, args = enc.keys[f]
                image |= 1 << enc.index[(neg, pred, tuple(mapping.get(x, x) for x in args))]
            goals = image
        return goals


class _Search:
    """Backward search over the planning graph with per-level nogood memoisation."""

    def __init__(self, enc: _Encoding, graph: _Graph, canon: _Canon | None):
        self.enc = enc
        self.graph = graph
        self.canon = canon
        self.nogoods: list[set[int]] = []
        self.raw: list[set[int]] = []  # goal sets as met (not canonical) known to fail
        self.nodes = 0
        self.memo_hits = 0

    def nogood_set(self, k: int) -> set[int]:
        while len(self.nogoods) <= k:
            self.nogoods.append(set())
        return self.nogoods[k]

    def assignments(self, k: int, goals: int) -> Iterator[tuple[int, int]]:
        """Sets of pairwise non-mutex actions at action level k-1 achieving ``goals``.

        Yields (chosen action ids mask, their preconditions mask), depth first: the most
        constrained open goal first, its no-op first, then real achievers by id.
        """
        enc = self.enc
        A = enc.A
        ach = self.graph.ach[k - 1]
        amut = self.graph.amutex[k - 1]
        add, pre = enc.add, enc.pre
        cost = enc.cost
        cost_key = (lambda a: (cost[a], a)) if enc.has_costs else None
        stack: list[tuple[int, int, int, int]] = [(goals, 0, 0, 0)]
        while stack:
            remaining, chosen, excluded, sub = stack.pop()
            if not remaining:
                yield chosen, sub
                continue
            best_n = 1 << 30
            best_g = -1
            best_c = 0
            r = remaining
            while r:
                low = r & -r
                r ^= low
                g = low.bit_length() - 1
                c = ach[g] & ~excluded
                if not c:
                    best_n = 0
                    break
                n = c.bit_count()
                if n < best_n:
                    best_n, best_g, best_c = n, g, c
            if best_n == 0:
                continue
            noop = A + best_g
            real = best_c & ~(1 << noop)
            order = sorted(_bits(real), key=cost_key, reverse=True) if cost_key else None
            for a in order if order is not None else sorted(_bits(real), reverse=True):
                stack.append(
                    (remaining & ~add[a], chosen | (1 << a), excluded | amut[a], sub | pre[a])
                )
            if best_c >> noop & 1:
                gbit = 1 << best_g
                stack.append(
                    (remaining & ~gbit, chosen | (1 << noop), excluded | amut[noop], sub | gbit)
                )

    def solve(self, goals: int, k: int) -> list[int] | None:
        """Chosen-action masks for action levels 0..k-1 reaching ``goals`` at level k."""
        if k == 0:
            return [] if not (goals & ~self.graph.props[0]) else None
        memo = self.nogood_set(k)
        if self.canon is None:
            key = goals
            if key in memo:
                self.memo_hits += 1
                return None
        else:
            while len(self.raw) <= k:
                self.raw.append(set())
            raw = self.raw[k]
            if goals in raw:  # skips the canonical form, the costly part of a memo hit
                self.memo_hits += 1
                return None
            key = self.canon(goals)
            if key in memo:
                self.memo_hits += 1
                raw.add(goals)
                return None
        self.nodes += 1
        for chosen, sub in self.assignments(k, goals):
            found = self.solve(sub, k - 1)
            if found is not None:
                found.append(chosen)
                return found
        memo.add(key)
        if self.canon is not None:
            self.raw[k].add(goals)
        return None


def _runs(task: Task, steps: list[list[int]]) -> bool:
    """Whether the steps (action ids, pairwise non-interfering) reach the goal from the start."""
    state = set(task.initial)
    for step in steps:
        acts = [task.actions[a] for a in step]
        if not all(ga.applicable(state) for ga in acts):
            return False
        for ga in acts:
            state -= ga.delete
        for ga in acts:
            state |= ga.add
    return task.goal_reached(state)


def _eliminate(task: Task, steps: list[list[int]]) -> list[list[int]]:
    """Drop actions the plan does not need, costliest first (greedy action elimination).

    Removing an action never makes two others interfere, so each candidate is checked by
    simulation alone. Keeps the number of steps (it is already the fewest possible).
    """
    order = sorted(
        ((i, a) for i, s in enumerate(steps) for a in s),
        key=lambda ia: (-task.actions[ia[1]].cost, ia[0], ia[1]),
    )
    current = [list(s) for s in steps]
    for i, a in order:
        if task.actions[a].cost <= 0:
            break
        trial = [list(s) for s in current]
        trial[i].remove(a)
        if _runs(task, trial):
            current = trial
    return current


def graphplan(task: Task, *, symmetry: bool = True, max_steps: int | None = None) -> ParallelPlan:
    """A step-optimal parallel plan for ``task``.

    symmetry: store nogoods canonically under interchangeable objects (same plan, faster on
        symmetric problems such as gripper).
    max_steps: give up with PlanningError beyond this many steps (None: run to the
        termination test).
    Raises UnsolvableError when no plan exists. ``plan.info`` holds planner, levels, nodes,
    nogoods, memo_hits, symmetry (class sizes) and time_s [s]; with action costs also cost
    (the plan's total cost) and cost_first_found.

    Action costs: the plan is step-optimal whatever the costs. Among plans with that many
    steps it is not guaranteed the cheapest: the backward search tries cheaper achievers first
    (after the no-op), and a post-pass drops, costliest first, every action whose removal
    leaves a valid plan; so the cost is at most that of the first plan found and no single
    action can be removed from it.
    """
    t0 = time.perf_counter()
    enc = _Encoding(task)
    if enc.goal_missing:
        names = " ".join(str(a) for a in enc.goal_missing[:5])
        raise UnsolvableError(task.name, f"goal atoms never reachable: {names}", 1)
    graph = _Graph(enc)
    classes = symmetry_classes(task) if symmetry else []
    search = _Search(enc, graph, _Canon(enc, classes) if classes else None)
    prev_count: int | None = None
    depth = 0
    while True:
        absent, clash = graph.goal_state(depth, enc.goal)
        if not absent and clash is None:
            found = search.solve(enc.goal, depth)
            if found is not None:
                chosen = [[a for a in _bits(m) if a < enc.A] for m in found]
                first_cost = sum(enc.cost[a] for s in chosen for a in s)
                if enc.has_costs:
                    chosen = _eliminate(task, chosen)
                steps = tuple(
                    Step(tuple(task.actions[a].action for a in s))
                    for s in chosen
                    if s or not enc.has_costs
                )
                info = {
                    "planner": "graphplan",
                    "levels": depth + 1,
                    "nodes": search.nodes,
                    "nogoods": sum(len(s) for s in search.nogoods),
                    "memo_hits": search.memo_hits,
                    "symmetry": [len(c) for c in classes],
                    "time_s": time.perf_counter() - t0,
                }
                if task.has_costs:
                    info["cost"] = sum(enc.cost[a] for s in chosen for a in s)
                    info["cost_first_found"] = first_cost
                return ParallelPlan(steps, info)
        flat = graph.levelled
        if flat is not None and depth > flat:
            if absent:
                names = " ".join(enc.describe(f) for f in absent[:5])
                raise UnsolvableError(
                    task.name, f"goal atoms never reachable: {names}", len(graph.props)
                )
            if clash is not None:
                a, b = (enc.describe(f) for f in clash)
                raise UnsolvableError(
                    task.name,
                    f"goals {a} and {b} are mutex once the planning graph has levelled off",
                    len(graph.props),
                )
            count = len(search.nogood_set(flat))
            if prev_count is not None and count == prev_count:
                raise UnsolvableError(
                    task.name,
                    f"the planning graph levelled off at level {flat} and its {count} nogood "
                    "goal sets stopped changing (Blum & Furst termination test)",
                    len(graph.props),
                )
            prev_count = count
        if max_steps is not None and depth >= max_steps:
            raise PlanningError(f"problem '{task.name}': no plan within {max_steps} steps")
        graph.extend()
        depth += 1
