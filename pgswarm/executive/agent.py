"""The decentralized agent: the paper's RunDecentralizedAgent loop (section 3.4) as a tick.

Every robot runs one :class:`Agent`. The runner calls :meth:`Agent.tick` once per control period;
a tick runs the paper's loop from line 3 until one Execute happened (or nothing more can be done
this tick), then TransmitTokens, ReceiveTokens and Evaluate (lines 20-27). The choices the paper
leaves open are listed in ``pgswarm/executive/README.md`` and marked ``[choice]`` below.

Line by line::

    2    currentState <- problem.initialConditions        __init__ (epoch 0)
    3    while plan is nil or not plan.isComplete          tick: done when the goal holds
    4-7  plan <- MakePlan; stepNum <- 1; successes <- {}   _run: program.plan_for(epoch state);
                                                          "successes" = this epoch's tokens
    8-11 step complete -> stepNum + 1, continue            _run (no tick consumed)
    12   action <- step.actions[groupNum]                  group modulo the step's action count
    13-15 action complete -> w.p. P switch, continue       _run: stop the behaviour; a switch
                                                          continues, no switch ends the tick idle
    16-17 Execute(behaviour, parameters, criteria)         one Behavior.tick()
    18-19 success -> new token                             Token(id, serial, epoch, action)
    20   TransmitTokens                                    Gossip.outgoing -> port.send
    21-22 ReceiveTokens                                    port.receive -> Gossip.incoming_all,
                                                          and adopt a newer epoch heard
    23   newState <- Evaluate(M_pred)                      only when counts or sensor changed
    24-27 changed -> plan nil, new initial state           a new epoch (hash chain)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from pgswarm.behaviors.base import Behavior, BehaviorFactory, Status
from pgswarm.comms.radio import RadioPort
from pgswarm.comms.sensor import SensorReading
from pgswarm.errors import ConfigError, choices
from pgswarm.executive.epochs import EpochRecord, child_epoch, root_epoch, state_text
from pgswarm.executive.events import EventLog, plan_text
from pgswarm.executive.gossip import Gossip
from pgswarm.executive.mappings import GroundAction, SwarmProgram, action_text
from pgswarm.executive.tokens import Token, TokenSet
from pgswarm.planning import Action, Atom, ParallelPlan

__all__ = ["DEFAULT_P_SWITCH_GROUPS", "GROUP_ASSIGNMENTS", "Agent"]

DEFAULT_P_SWITCH_GROUPS = 0.1
"""[choice] P_switchGroups: chance per idle tick that an agent on a completed action re-draws its
group. 0.1 moves an idle agent after ~10 ticks on average: quick next to the hundreds of ticks
an action takes, slow enough that agents do not all leave at once."""

GROUP_ASSIGNMENTS = ("random", "round-robin")

_GROUP_SPAN = 2520
"""[choice] A random initial group number is drawn from 0..2519 (lcm of 1..10) so that
``group % n`` is exactly uniform for any step of up to 10 parallel actions."""


class Agent:
    """One robot's executive.

    agent_id: unique id; program: the run's shared problem and mappings; make_behavior: makes
    this robot's behaviours; index: the agent's number in the swarm (round-robin groups); seed:
    of this agent's random draws (mixed with ``index``, so one seed for the whole swarm is fine);
    p_switch_groups: P_switchGroups in [0, 1]; group_assignment: 'random' or 'round-robin';
    log: run log (None: no logging); max_iterations: loop iterations per tick at most;
    max_tokens: tokens per radio message at most; inspect_goal: before the agent counts itself
    done, its robot takes a last look at the rows (the ``inspect_rows`` behaviour, which
    succeeds at once where the skills cannot count rows): a row seen short is a sensor report
    and the agent replans instead of finishing.
    """

    def __init__(
        self,
        agent_id: str,
        program: SwarmProgram,
        make_behavior: BehaviorFactory,
        *,
        index: int,
        seed: int,
        p_switch_groups: float = DEFAULT_P_SWITCH_GROUPS,
        group_assignment: str = "random",
        log: EventLog | None = None,
        max_iterations: int = 8,
        max_tokens: int = 32,
        inspect_goal: bool = False,
    ) -> None:
        if group_assignment not in GROUP_ASSIGNMENTS:
            raise ConfigError(
                f"unknown group assignment {group_assignment!r}; "
                f"choices: {choices(GROUP_ASSIGNMENTS)}",
                key="group_assignment",
            )
        if not 0.0 <= p_switch_groups <= 1.0:
            raise ConfigError(
                f"p_switch_groups must be in [0, 1], got {p_switch_groups!r}",
                key="p_switch_groups",
            )
        self.agent_id = agent_id
        self.program = program
        self.make_behavior = make_behavior
        self.index = index
        self.p_switch_groups = float(p_switch_groups)
        self.group_assignment = group_assignment
        self.log = log if log is not None and log.enabled else None
        self.max_iterations = max_iterations
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
        # [choice] round-robin: group = index (mod the step's action count, line 12).
        self.group = (
            index if group_assignment == "round-robin" else int(self._rng.integers(_GROUP_SPAN))
        )
        self.tokens = TokenSet()
        self.gossip = Gossip(agent_id, self.tokens, max_tokens=max_tokens)
        self.plan: ParallelPlan | None = None
        self.step_index = 0
        self.replans = 0
        self.done = False
        self.current_action: Action | None = None
        self._serial = 0
        self._behavior: Behavior | None = None
        self._behavior_action: GroundAction | None = None
        self._observed: Callable[[], int] | None = None  # the behaviour's observed(), if any
        self._removed: Callable[[], list[tuple[str, str]]] | None = None  # its removed()
        self._short: Callable[[], list[tuple[str, dict[str, int]]]] | None = None  # its short()
        self._observed_sent: dict[tuple[str, str], int] = {}
        self._unsolvable_logged = False
        self.inspect_goal = inspect_goal
        self._inspection: Behavior | None = None  # the running inspect_rows, if any
        self._inspected: object | None = None  # the state object the last inspection passed
        # M_pred, grounded: atoms, their truth values and which counts each one reads.
        self._preds = program.mappings.ground_predicates()
        self._truth = [False] * len(self._preds)
        deps: dict[str, list[int]] = {}
        for i, gp in enumerate(self._preds):
            for key in gp.value.counts:
                deps.setdefault(key, []).append(i)
        self._deps = {k: tuple(v) for k, v in deps.items()}
        self._sensor_preds = tuple(i for i, gp in enumerate(self._preds) if gp.value.uses_sensor)
        self._dirty_all = True
        self._dirty_sensor = False
        self._dirty_keys: set[str] = set()
        self._complete_cache: dict[str, bool] = {}
        self._count_cache: dict[str, int] = {}
        self._count_version = -1
        self._count_record: EpochRecord | None = None
        self._count_records = -1
        self._ready: GroundAction | None = None  # quiet-tick fast path (see tick)
        self._goal_state: frozenset[Atom] | None = None
        self._goal = False
        self._plan_ground: tuple[tuple[GroundAction, ...], ...] = ()
        # External sensor: the latest fresh report, if any.
        self._reading: SensorReading | None = None
        self._reading_totals: dict[str, int] = {}
        self._last_reading_time = -1
        self._known_reading: SensorReading | None = None  # the newest report seen, relayed
        # Epochs.
        self._records: dict[str, EpochRecord] = {}
        self.record = root_epoch(program.problem.initial)
        self.current_state: frozenset[Atom] = self.record.state
        self._enter(self.record, now=0, kind=None)

    # ------------------------------------------------------------------ public state

    @property
    def epoch(self) -> str:
        """Id of the current plan epoch."""
        return self.record.id

    @property
    def running_behavior(self) -> Behavior | None:
        """The behaviour running the current action (as the factory made it), or None."""
        return self._behavior

    # ------------------------------------------------------------------ EvalContext

    def count(self, action: str) -> int:
        """Tokens of ``action`` that the current epoch counts (its own + inherited: successes
        minus removals), raised to the largest observation of it (see :meth:`_observe`); a
        removal in a later epoch of the chain lowers an earlier epoch's floor too."""
        tokens = self.tokens
        rec = self.record
        cache = self._count_cache
        if (
            self._count_version != tokens.version
            or self._count_record is not rec
            or self._count_records != len(self._records)
        ):
            # Counts read only the token set, the current epoch and the records of its chain:
            # cached until one of them changes (a predicate or criterion reads the same count
            # many times per evaluation).
            cache.clear()
            self._count_version = tokens.version
            self._count_record = rec
            self._count_records = len(self._records)
        else:
            got = cache.get(action)
            if got is not None:
                return got
        got = cache[action] = self._count(action)
        return got

    def _count(self, action: str) -> int:
        """:meth:`count` without its cache."""
        rec = self.record
        tokens = self.tokens
        n = tokens.count(rec.id, action)
        floor = tokens.floor(rec.id, action)
        later = tokens.removals(rec.id, action)  # removals in the epochs after ``rec``
        while action in rec.inherit and rec.parent is not None:
            parent = self._records.get(rec.parent)
            if parent is None:
                break
            rec = parent
            n += tokens.count(rec.id, action)
            floor = max(floor, tokens.floor(rec.id, action) - later)
            later += tokens.removals(rec.id, action)
        return n if n >= floor else floor  # [choice] an observation is a floor, not a success

    def init(self, atom: str) -> bool:
        """Whether ``atom`` (PDDL text) holds in the current plan's initial state."""
        return atom in self._init_texts

    def sensor(self, area: str, colour: str | None) -> int:
        """Bricks of ``colour`` (None: all) in ``area`` in the fresh sensor report (0: none)."""
        if self._reading is None:
            return 0
        if colour is None:
            return self._reading_totals.get(area, 0)
        return int(self._reading.counts.get((area, colour), 0))

    def sensed(self, area: str) -> bool:
        """Whether a fresh sensor report observed ``area``."""
        return self._reading is not None and area in self._reading_totals

    def viewed(self, area: str) -> bool:
        """Whether the fresh report observed ``area`` and is a robot's own view of it."""
        return self._reading is not None and self._reading.by_robot and self.sensed(area)

    # ------------------------------------------------------------------ the loop

    def sense_external(self, reading: SensorReading) -> None:
        """An external sensor report reached this agent (call before :meth:`tick`).

        [choice] A report is *fresh* from its arrival until the agent replans (it is then part
        of the new epoch's initial state); adopting a neighbour's epoch keeps it fresh when that
        epoch's chain has not used it (``EpochRecord.sensed_at`` older). The newest report
        seen is relayed in every message (state information, like tokens), so a report heard
        by one agent reaches the swarm even when that agent's own replan loses a fork. Reports
        not newer than one already seen, or than the chain's ``sensed_at``, are ignored, so a
        late, stale report cannot undo a newer one.
        """
        if reading.time <= self._last_reading_time or reading.time <= self.record.sensed_at:
            return  # seen already, or older than what the epoch chain is based on
        self._last_reading_time = reading.time
        self._known_reading = reading
        if self._reading is not None and reading.counts == self._reading.counts:
            self._reading = reading  # same counts: nothing to re-evaluate
            return
        self._reading = reading
        totals: dict[str, int] = {}
        for (area, _), n in reading.counts.items():
            totals[area] = totals.get(area, 0) + int(n)
        self._reading_totals = totals
        self._dirty_sensor = True
        self._complete_cache.clear()  # criteria may read the sensor too
        self._ready = None

    def tick(self, port: RadioPort, now: int) -> None:
        """One control period: loop lines 3-19 until one Execute, then lines 20-27.

        port: this agent's radio; now: the tick number [ticks].
        """
        if not self.done:
            ready = self._ready
            if ready is not None and ready is self._behavior_action:
                # Nothing changed since the last tick's Execute (no token, epoch, group or
                # behaviour change): the loop would reach the same action; run it directly.
                self._execute(ready, now)
            else:
                self._run(now)
        # Line 20: TransmitTokens (a done agent keeps relaying: knowledge for late joiners).
        port.send(self.gossip.outgoing(self._chain, now, self._known_reading))
        # Lines 21-22: ReceiveTokens.
        msgs = port.receive()
        if msgs:
            self._receive(msgs, now)
        # Lines 23-27: Evaluate, and replan when the state changed.
        if self._dirty_all or self._dirty_sensor or self._dirty_keys:
            self._evaluate(now)
        state = self.current_state
        if state is not self._goal_state:  # plan.isComplete, cached per state object
            self._goal_state = state
            self._goal = self.program.goal_holds(state)
        done = self._goal
        if not done and self._inspection is not None:
            self._inspection.stop()
            self._inspection = None
        elif done and self.inspect_goal and not self._inspected_state(state, now):
            done = False
        if done != self.done:
            self.done = done
            if done:
                self._stop_behavior()
                self.current_action = None
                if self.log is not None:
                    self.log.record(now, self.agent_id, "done", f"epoch={self.record.id}")

    def stop(self) -> None:
        """The robot leaves the swarm (or the run ends): stop its running behaviour."""
        self._stop_behavior()
        if self._inspection is not None:
            self._inspection.stop()
            self._inspection = None
        self.current_action = None

    def _inspected_state(self, state: object, now: int) -> bool:
        """[choice] Whether the robot's last look at the rows (``inspect_goal``) has passed
        for ``state`` (the state object in which the goal holds): one tick of the
        ``inspect_rows`` behaviour otherwise, its rows seen short taken as sensor reports
        (``_row_seen``: a report that changes the state makes the goal fail and the agent
        replan). A state passed once is not inspected again."""
        if self._inspected is state:
            return True
        if self._inspection is None:
            self._stop_behavior()
            self.current_action = None
            self._inspection = self.make_behavior("inspect_rows", {})
            if self.log is not None:
                self.log.record(now, self.agent_id, "inspect", f"epoch={self.record.id}")
        status = self._inspection.tick()
        short = getattr(self._inspection, "short", None)
        taken = False
        if short is not None:
            for area, view in short():
                taken |= self._row_seen(area, view, now)
        if status is Status.RUNNING and not taken:
            return False
        self._inspection.stop()
        self._inspection = None
        if taken:  # the state changes (next Evaluate): not done; a new state gets a new look
            return False
        self._inspected = state
        return True

    def _run(self, now: int) -> None:
        self._ready = None
        for _ in range(self.max_iterations):
            if self.program.goal_holds(self.current_state):  # line 3: plan.isComplete
                return
            if self.plan is None:  # lines 4-7
                plan = self.program.plan_for(self.record.state)
                if plan is None:
                    self._stop_behavior()
                    self.current_action = None
                    if self.log is not None and not self._unsolvable_logged:
                        self.log.record(
                            now, self.agent_id, "unsolvable", state_text(self.record.state)
                        )
                    self._unsolvable_logged = True
                    return  # [choice] wait, gossiping, until the evaluated state changes
                self.plan = plan
                self.step_index = 0
                ground_action = self.program.mappings.ground_action
                self._plan_ground = tuple(
                    tuple(ground_action(a) for a in step.actions) for step in plan.steps
                )
                if self.log is not None:
                    self.log.record(
                        now, self.agent_id, "plan", f"epoch={self.record.id} {plan_text(plan)}"
                    )
            steps = self.plan.steps
            if self.step_index >= len(steps):
                return  # every step complete; Evaluate will see the goal or replan
            step = steps[self.step_index]  # line 8
            grounds = self._plan_ground[self.step_index]
            if self._step_complete(grounds):  # lines 9-11
                self.step_index += 1
                if self.log is not None:
                    self.log.record(now, self.agent_id, "step", f"{self.step_index} {step}")
                continue
            n = len(grounds)
            ground = grounds[self.group % n]  # line 12 ([choice] modulo)
            self.current_action = ground.action
            if self._complete(ground):  # lines 13-15
                self._stop_behavior()
                if n > 1 and self._rng.random() < self.p_switch_groups:
                    self.group = int(self._rng.integers(n))
                    if self.log is not None:
                        self.log.record(
                            now, self.agent_id, "switch", f"{self.group} {step.actions[self.group]}"
                        )
                    continue
                return  # [choice] idle tick on a completed action
            self._execute(ground, now)  # lines 16-19
            if self._behavior_action is ground:
                self._ready = ground
            return

    def _execute(self, ground: GroundAction, now: int) -> None:
        if self._behavior is None or self._behavior_action is not ground:
            self._stop_behavior()
            self._behavior = self.make_behavior(ground.behavior, ground.params)
            self._behavior_action = ground
            self._observed = getattr(self._behavior, "observed", None)
            self._removed = getattr(self._behavior, "removed", None)
            self._short = getattr(self._behavior, "short", None)
        status = self._behavior.tick()
        if self._observed is not None:
            seen = self._observed()
            if seen > 0:
                self._observe(ground, seen, now)
        if self._removed is not None:
            for area, colour in self._removed():
                self._remove(area, colour, now)
        if self._short is not None:
            for area, view in self._short():
                self._row_seen(area, view, now)
        if status is Status.SUCCESS:
            token = Token(self.agent_id, self._serial, self.record.id, ground.key)
            self._serial += 1
            self._add(token)
            if self.log is not None:
                self.log.record(now, self.agent_id, "token", f"{ground.key} epoch={token.epoch}")
        elif status is Status.FAILURE:
            # [choice] a failed behaviour is stopped; the next tick starts a fresh one.
            self._stop_behavior()

    def _observe(self, ground: GroundAction, seen: int, now: int) -> None:
        """[choice] The behaviour's own sensing shows its target reached as if by ``seen``
        successes (e.g. every slot of the destination seen occupied). When that is more than
        this epoch counts, an observation token (a floor of ``seen``) is made and gossiped like
        a success: tokens lost with a removed robot can no longer leave a physically finished
        action incomplete forever."""
        key = ground.key
        rec_id = self.record.id
        removed = self.tokens.removals(rec_id, key)
        level = seen + removed  # a removal since the last observation makes a new one worth it
        if self._observed_sent.get((rec_id, key), 0) >= level or self.count(key) >= seen:
            return
        self._observed_sent[(rec_id, key)] = level
        token = Token(self.agent_id, self._serial, rec_id, key, seen, seen_removals=removed)
        self._serial += 1
        self._add(token)
        if self.log is not None:
            self.log.record(now, self.agent_id, "observe", f"{key} >= {seen} epoch={rec_id}")

    def _remove(self, area: str, colour: str, now: int) -> None:
        """[choice] This robot took a ``colour`` brick out of ``area`` (not as its action's
        job): every action of the current plan that fills ``area`` with ``colour`` and counts
        more than zero in this epoch gets a removal token, so a row emptied again (a robot
        clearing the rows in front of its own destination) no longer counts as filled. The
        check for a positive count keeps a stray that no success ever counted from pushing a
        count below the bricks really laid."""
        for step in self._plan_ground:
            for ground in step:
                params = ground.params
                if params.get("destination") != area or params.get("item") != colour:
                    continue
                if self.count(ground.key) <= 0:
                    continue
                token = Token(self.agent_id, self._serial, self.record.id, ground.key, removal=True)
                self._serial += 1
                self._add(token)
                if self.log is not None:
                    self.log.record(
                        now, self.agent_id, "removal", f"{ground.key} epoch={token.epoch}"
                    )

    def _row_seen(self, area: str, view: Mapping[str, int], now: int) -> bool:
        """[choice] The robot's own whole view of a row ({world colour: bricks}; collect's row
        watch: a row behind its destination seen short for a while) counts as a sensor report
        of that one area when it would change the state, e.g. the initial state says
        "area2 contains yellow" and the row holds three yellows of four: the agent then
        replans from the state the view shows (M_pred's ``viewed`` branch), like after the
        paper's external sensor, and the report is relayed to the swarm with the tokens.
        A view that changes nothing is dropped (a fresh report is evaluated until the next
        replan, so an idle one would freeze the area's predicates), and so is one while an
        external report is fresh (it may cover more areas). Returns whether it was taken."""
        if self._reading is not None or now <= self._last_reading_time:
            return False
        if now <= self.record.sensed_at:
            return False
        colours = sorted(set(self.program.mappings.objects.values()) | set(view))
        counts = {(area, c): int(view.get(c, 0)) for c in colours}
        reading = SensorReading(now, counts, by_robot=True)
        before = [bool(self._preds[i].value.fn(self)) for i in self._sensor_preds]
        self._reading = reading
        self._reading_totals = {area: sum(reading.counts.values())}
        try:
            after = [bool(self._preds[i].value.fn(self)) for i in self._sensor_preds]
        finally:
            self._reading, self._reading_totals = None, {}
        if after == before:
            return False
        if self.log is not None:
            seen = " ".join(f"{c}={n}" for (_, c), n in sorted(reading.counts.items()) if n)
            self.log.record(now, self.agent_id, "row", f"{area} {seen or 'empty'}")
        self.sense_external(reading)
        return True

    def _stop_behavior(self) -> None:
        if self._behavior is not None:
            self._behavior.stop()
            self._behavior = None
            self._behavior_action = None
            self._observed = None
            self._removed = None
            self._short = None

    # ------------------------------------------------------------------ completion

    def _complete(self, ground: GroundAction) -> bool:
        """[choice] An action is complete when its M_act criterion holds in this epoch."""
        got = self._complete_cache.get(ground.key)
        if got is None:
            got = self._complete_cache[ground.key] = bool(ground.complete.fn(self))
        return got

    def _step_complete(self, grounds: tuple[GroundAction, ...]) -> bool:
        """[choice] A step is complete when all its actions are."""
        return all(self._complete(g) for g in grounds)

    # ------------------------------------------------------------------ tokens and epochs

    def _add(self, token: Token) -> None:
        if self.tokens.add(token):
            self.gossip.note(token)
            self._token_arrived(token)

    def _token_arrived(self, token: Token) -> None:
        if token.epoch in self._relevant:
            self._dirty_keys.add(token.action)
            self._complete_cache.clear()
            self._ready = None

    def _receive(self, msgs: list[object], now: int) -> None:
        new, best_msg, reading = self.gossip.receive(
            msgs, now, self.record, self._last_reading_time
        )
        for token in new:
            self._token_arrived(token)
        if reading is not None:
            self.sense_external(reading)  # relayed state information
        if best_msg is not None:
            # The newest epoch heard: adopting only the best head ends where adopting them one
            # by one would (is_newer is a total order).
            for rec in best_msg.epochs:
                self._records.setdefault(rec.id, rec)
            head = best_msg.epochs[0]
            carry = self._carried(head)
            self._enter(head, now, "adopt")
            for action, removal in carry:
                token = Token(self.agent_id, self._serial, head.id, action, removal=removal)
                self._serial += 1
                self._add(token)

    def _carried(self, head: EpochRecord) -> list[tuple[str, bool]]:
        """[choice] This agent's own successes (and removals) of its current epoch that the
        adopted ``head`` would not count: (action, removal?) per token, re-issued in ``head``
        with the same kind (a carried removal stays a removal).

        A fork's losing branch is abandoned, but the bricks its agents moved are in the world.
        When ``head`` does not descend from the current epoch (a sibling branch: it cannot
        count our epoch's tokens), each agent carries its *own* tokens of the current epoch over
        for the actions that would be inherited across a replan to head's state (in both plans,
        effects not holding yet). Each agent carries only its own, once, so nothing is counted
        twice; those of an agent removed before adopting are left to observations.
        """
        current = self.record.id
        rec: EpochRecord | None = head
        while rec is not None:  # does head descend from the current epoch?
            if rec.id == current:
                return []
            rec = self._records.get(rec.parent) if rec.parent is not None else None
        mine = [t for t in self.tokens.own(self.agent_id) if t.epoch == current and not t.observed]
        if not mine:
            return []
        keep = self._inherited(head.state)
        return [(t.action, t.removal) for t in mine if t.action in keep]

    def _enter(self, record: EpochRecord, now: int, kind: str | None) -> None:
        """Make ``record`` the current epoch: line 7's fresh successes, line 26's new state."""
        self._records.setdefault(record.id, record)
        self.record = record
        self.current_state = record.state
        self._init_texts = frozenset(str(a) for a in record.state)
        self.plan = None
        self.step_index = 0
        self._unsolvable_logged = False
        chain = [record]
        rec = record
        while rec.inherit and rec.parent is not None and rec.parent in self._records:
            rec = self._records[rec.parent]
            chain.append(rec)
        self._chain: tuple[EpochRecord, ...] = tuple(chain)
        self._relevant = frozenset(r.id for r in chain)
        reading = self._reading
        if kind == "adopt" and reading is not None and reading.time > record.sensed_at:
            # [choice] A report the adopted chain has not used is news to it: keep it fresh.
            self._dirty_sensor = True
        else:
            self._reading = None  # consumed: part of the new initial state
            self._reading_totals = {}
            self._dirty_sensor = False
        self._dirty_all = True
        self._dirty_keys.clear()
        self._complete_cache.clear()
        self._ready = None
        if kind is not None and self.log is not None:
            self.log.record(
                now,
                self.agent_id,
                kind,
                f"epoch={record.id} depth={record.depth} state={state_text(record.state)}",
            )

    def _evaluate(self, now: int) -> None:
        """Line 23 on the predicates whose inputs changed; lines 24-27 when the state changed."""
        preds = self._preds
        truth = self._truth
        if self._dirty_all:
            indices: range | set[int] = range(len(preds))
        else:
            idx: set[int] = set()
            for key in self._dirty_keys:
                idx.update(self._deps.get(key, ()))
            if self._dirty_sensor:
                idx.update(self._sensor_preds)
            indices = idx
        for i in indices:
            truth[i] = bool(preds[i].value.fn(self))
        self._dirty_all = self._dirty_sensor = False
        self._dirty_keys.clear()
        state = self.current_state
        if all((preds[i].atom in state) == truth[i] for i in indices):
            return
        new_state = frozenset(gp.atom for gp, t in zip(preds, truth, strict=True) if t)
        if new_state == state:
            return
        # Lines 24-27: a new epoch whose plan starts from the observed state.
        sensed_at = self._reading.time if self._reading is not None else None
        child = child_epoch(
            self.record, new_state, self._inherited(new_state), sensed_at, created_at=now
        )
        self.replans += 1
        self._enter(child, now, "replan")
        self._truth = [gp.atom in new_state for gp in preds]

    def _inherited(self, new_state: frozenset[Atom]) -> frozenset[str]:
        """[choice] The actions whose count continues from the current epoch into the next.

        An action of both the old and the new plan (any step) whose effects do not hold yet
        in the new state: work toward it (a half-filled south1 when north1 finished first; green
        bricks laid in area3 before a sensor report moved the swarm back to emptying) keeps
        counting. An action whose effects already hold starts again from zero when it is
        needed again, and one that left the plan breaks the chain, so a state seen before
        never reuses old fills.
        """
        old = self.plan if self.plan is not None else self.program.plan_for(self.record.state)
        new = self.program.plan_for(new_state)
        if not old or not new:
            return frozenset()
        before = {a for step in old.steps for a in step.actions}
        return frozenset(
            action_text(a)
            for step in new.steps
            for a in step.actions
            if a in before and not self.program.effects_hold(a, new_state)
        )

    def status(self) -> Mapping[str, object]:
        """A summary for logs and tests: epoch, depth, step, group, action, tokens, done."""
        return {
            "agent": self.agent_id,
            "epoch": self.record.id,
            "depth": self.record.depth,
            "step": self.step_index,
            "group": self.group,
            "action": None if self.current_action is None else str(self.current_action),
            "tokens": len(self.tokens),
            "replans": self.replans,
            "done": self.done,
        }
