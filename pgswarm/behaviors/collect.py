"""collect(item, source, destination): the paper's foraging behaviour, over skills.

"Navigate to the source, then wander looking for a brick of that colour; when you find one,
pick it up, navigate to the destination, and drop it off; repeat." Source and destination are
region names of the layout: ``field`` (loose bricks on the floor) or an area (bricks in slots).
Each brick delivered (placed into a slot of the destination area, or put down in the field)
makes :meth:`Collect.tick` return SUCCESS once; the behaviour then starts the next trip.

States: SEEK (look for a brick of the item colour at the source; wander there), VISIT (found
nothing for a long time: wait at the destination for a while), APPROACH (drive
to the brick seen), PICK, DELIVER (drive to a slot believed free, or to a random drop point in
the field), PLACE, and DISCARD (a brick of another colour is in the gripper: put it down in the
field first; this is not a delivery).

Choices the paper leaves open (documented here, tested in tests/behaviors/test_collect.py):
- Source ``field`` means any brick on the floor: bricks only reach the floor inside the field
  (a robot drives into the field before putting one down), so nothing can be lost.
- The robot remembers which slots it has seen occupied; a slot out of view counts as free until
  seen. It targets the nearest slot believed free; after ``DELIVER_PATIENCE`` seconds without
  arriving (crowding) it marks that slot as blocked for a while and tries another. When it
  believes every slot full it waits ``WAIT_OFFSET`` in front of the area, holding the brick,
  looking again, until the executive stops it (the completion tokens reach it).
- A robot that sees no brick of its item at the source (one it has not failed to pick lately;
  bricks of its item already in a row do not count) for ``SEEK_PATIENCE`` seconds goes to
  the destination and waits in front of it for ``VISIT_TIME`` before seeking again: the job may be
  done, and the robots that know it (their success tokens) are near the destination. Without
  this, robots hunting for bricks that no longer exist never meet the ones that finished.
- A brick the robot failed to pick (crowded by others, out of reach of every clear approach)
  is passed over for ``BLOCKED_TIME`` while others are seen: it is remembered by position
  (within ``SHUN_RADIUS``), since a detection id need not survive leaving the view.
- Rows in front of the destination (areas nearer the field whose span overlaps it) must be
  empty to reach it: the robot's base stands over them when it places, and the domain fills a
  row only when those in front are empty. A brick seen lying in one (shoved or dropped there)
  is taken out first by a robot with empty hands: delivered if it is of the item's colour,
  else put down in the field (not a delivery).
- A robot filling a row from the field takes a brick of another colour lying in that row out
  to the field, as one in a row in front (a row only ever holds its fill's colour), and tidies
  bricks of its item that are out of place:
  in its destination or the row right behind it but not seated (``Sighting.seated``: pushed
  into the gap between rows or out in front, where the robot still attributes them to the
  nearest row), or sitting in the row behind among more bricks of other colours. It takes
  them and delivers them into its destination. The pick reports the row it came from, so the
  executive takes the brick off that row's count (:meth:`Collect.removed`): a brick counted
  when placed and knocked out afterwards is counted once, not twice. Before it takes a brick
  to tidy the robot looks at it from near on arrival and again ``CONFIRM_TIME`` later: the
  pose estimate's error (1.5 deg, correlated over ~5 s) shows a seated brick at a row's end
  4-6 cm off now and then, and a brick pulled out of a finished row for nothing disturbs its
  neighbours. In the flat world bricks are in slots or on the floor, so none of this arises
  there.
- Durations are in seconds and counted in ticks of the skills' control period (``Skills.dt``),
  so the flat world (0.2 s) and the twin (0.05 s) wait equally long.
- :meth:`Collect.observed` reports what the robot's own camera established: once it has seen
  every slot of its destination area holding a brick of its item (its belief, updated while
  delivering and while waiting in front of the area in VISIT; from the second VISIT on, the
  robot moves on to slots it has not seen so recently), the area's slot count, else 0. The
  executive turns that into an observation token (a floor on the action's count), so a finished
  row completes even when success tokens were lost with a removed robot. Colours count: with a
  pose estimate a few degrees off, the full row behind looks like the destination (measured in
  the twin: a 3-robot run's greens seen 6 cm off, in area4, made "area4 full of white" while two
  whites were still in the grippers). Where the skills give sightings a lifetime
  (``Skills.sighting_lifetime``: the twin's 20 s), only sightings that recent count: other
  robots take bricks out of rows unseen; the flat world's rows change only by counted actions.
- :meth:`Collect.short` reports what the robot sees of the rows behind its destination (filled
  before it: the robot working at a row sees them over it): a row that, in ``SHORT_VIEWS``
  whole views (``Skills.row_view``) over at least ``SHORT_TIME`` and none full of a colour,
  holds fewer bricks of that colour than it has slots. The executive takes such a view as a
  sensor report of that row when it contradicts the state (the state says the row contains
  its colour): a brick knocked out of a finished row (pushed into the row behind, or onto the
  floor, by a robot working at the next row) makes the swarm replan and refill the row,
  instead of finishing with the row short while the tokens count it full. The flat world's
  rows change only by counted actions (its ``row_view`` is None).
- :meth:`Collect.stop` KEEPS a carried brick: the robot halts holding it. The next collect()
  delivers it if the colour matches its item, otherwise it discards it in the field first. A real
  robot cannot drop a brick in front of the target rows without spoiling them, and keeping it
  means no brick is ever lost, which the completion criteria (area size == brick count) need.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import Enum

import numpy as np

from pgswarm.behaviors.row_watch import RowWatch
from pgswarm.core.skills import FIELD, SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN, Sighting, Skills
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError, choices
from pgswarm.scenario import BRICK_COLORS

__all__ = ["Collect", "Phase"]

LOOK_EVERY_SEEK = 0.4
"""While seeking, run the brick detector every this many seconds."""
LOOK_EVERY = 1.0
"""While approaching a brick or a slot, re-check what the camera sees every this many seconds."""
DELIVER_PATIENCE = 40.0
"""Seconds of driving toward one slot before trying another (crowding at the rows)."""
APPROACH_PATIENCE = 30.0
"""Seconds of driving toward one seen brick before giving up on it."""
BLOCKED_TIME = 60.0
"""How long a slot given up on, or a brick that could not be picked, is avoided [s]."""
SEEK_PATIENCE = 80.0
"""Seconds of seeking without seeing any brick of the item before the robot goes to look."""
VISIT_TIME = 30.0
"""Seconds a robot that found nothing spends at the destination (see the module doc)."""
WAIT_OFFSET = 1.0
"""Robots that wait at an area (nothing to do, or it looks full) stand this far in front of it,
toward the field [m], so that they do not block the robots delivering there."""
SHUN_RADIUS = 0.05
"""A seen brick within this of one that could not be picked counts as that brick [m]."""
CONFIRM_TIME = 6.0
"""A brick to tidy is looked at from near on arrival and again this long after [s], the robot
halted: longer than the ~5 s over which the pose estimate's error is
correlated, so that one bad pose (a brick seen 4-6 cm off at the end of its row) does not
pull a seated brick out of a finished row."""


NEVER = -(1 << 40)
"""A tick long before any run began (a slot not seen holding the item)."""


def _ticks(seconds: float, dt: float) -> int:
    """A duration [s] as a whole number of control periods of dt [s] (at least 1)."""
    return max(1, round(seconds / dt))


class Phase(Enum):
    """States of the collect() state machine."""

    SEEK = "seek"
    APPROACH = "approach"
    PICK = "pick"
    DELIVER = "deliver"
    PLACE = "place"
    DISCARD = "discard"
    VISIT = "visit"


class Collect:
    """collect(item, source, destination) for one robot.

    Args:
        skills: the robot's skills.
        item: brick colour to collect (one of BRICK_COLORS).
        source, destination: region names ('field' or an area of the layout), different.
        rng: the robot's numpy Generator (drop points, tie-breaks).

    Raises:
        ConfigError: unknown colour or region, or source == destination.
    """

    name = "collect"

    def __init__(
        self,
        skills: Skills,
        item: str,
        source: str,
        destination: str,
        rng: np.random.Generator,
    ):
        if item not in BRICK_COLORS:
            raise ConfigError(
                f"collect: unknown item '{item}'; colours: {choices(BRICK_COLORS)}", key="item"
            )
        if source == destination:
            raise ConfigError(
                f"collect: source and destination are both '{source}'", key="destination"
            )
        self.skills = skills
        dt = skills.dt
        self._look_seek = _ticks(LOOK_EVERY_SEEK, dt)
        self._look = _ticks(LOOK_EVERY, dt)
        # A row counts as seen full only on sightings of its slots this recent (None: any).
        lifetime = skills.sighting_lifetime
        self._full_within = None if lifetime is None else _ticks(lifetime, dt)
        self._deliver_patience = _ticks(DELIVER_PATIENCE, dt)
        self._approach_patience = _ticks(APPROACH_PATIENCE, dt)
        self._blocked_ticks = _ticks(BLOCKED_TIME, dt)
        self._seek_patience = _ticks(SEEK_PATIENCE, dt)
        self._visit_ticks = _ticks(VISIT_TIME, dt)
        self._shunned: list[tuple[float, float, int]] = []  # (x, y [m], until tick)
        self._front = self._rows_in_front(skills, destination)
        self._tidied = self._rows_tidied(skills, destination) if source == FIELD else frozenset()
        # Bricks of every colour matter where rows in front are cleared or the rows filled are
        # tidied (strays of another colour); an emptying action looks for its item only.
        self._look_for: str | None = None if self._front or self._tidied else item
        self._tidying = False  # the brick approached is one to tidy (_to_tidy)
        self._confirm_at = -1  # behaviour tick of the second near look at it (-1: not yet)
        self._confirm_ticks = _ticks(CONFIRM_TIME, dt)
        self.item = item
        self.source = source
        self.destination = destination
        self.rng = rng
        skills.region(source)  # validates the names (ConfigError lists the regions)
        field = skills.region(FIELD)
        self._field_lo = field.low.tolist()
        self._field_hi = field.high.tolist()
        self._slots: list[list[float]] = []
        self._belief = np.zeros(0, np.int8)
        # behaviour tick each slot was last seen holding a brick of the item (NEVER: not so
        # at its last sighting)
        self._item_at = np.zeros(0, np.int64)
        self._blocked_until = np.zeros(0, np.int64)
        if destination != FIELD:
            self._slots = skills.slots(destination).tolist()
            self._belief = np.full(len(self._slots), SLOT_UNSEEN, np.int8)
            self._item_at = np.full(len(self._slots), NEVER, np.int64)
            self._blocked_until = np.zeros(len(self._slots), np.int64)
        else:
            skills.region(destination)
        self.phase = Phase.SEEK
        self.deliveries = 0
        self._clock = 0  # ticks of this behaviour
        self._since = 0  # ticks in the current phase
        self._target = (0.0, 0.0)
        self._handle = -1
        self._slot = -1
        self._entry: tuple[float, float] | None = None
        self._discard_point: tuple[float, float] | None = None
        self._dropping = False  # a put_down in progress (DISCARD)
        self._last_seen = 0  # behaviour tick at which a brick of the item was last seen
        self._wait_at = (0.0, 0.0)
        self._observed = 0
        self._visits = 0  # VISIT phases entered
        self._events_read = len(skills.events)  # skill events before this behaviour began
        # Rows behind the destination, watched for bricks knocked out of them (short()).
        self._watched: tuple[str, ...] = ()
        if source == FIELD and destination != FIELD:
            self._watched = tuple(
                a for a in skills.areas() if destination in self._rows_in_front(skills, a)
            )
        self._row_watch = RowWatch(skills, self._watched, dt)

    def observed(self) -> int:
        """Successes that the robot's own sensing shows reached: the destination's slot count
        once every slot has been seen occupied, else 0 (see the module doc)."""
        return self._observed

    def removed(self) -> list[tuple[str, str]]:
        """(area, colour) of each brick this robot picked out of a row since the last call,
        but for its source area's item (taking those out is this action's job); see
        pgswarm.behaviors.base."""
        events = self.skills.events
        if len(events) == self._events_read:
            return []
        out = [
            (e.area, e.colour)
            for e in events[self._events_read :]
            if e.kind == "picked"
            and e.area is not None
            and e.area != FIELD
            and e.colour is not None
            and not (e.area == self.source and e.colour == self.item)
        ]
        self._events_read = len(events)
        return out

    def short(self) -> list[tuple[str, dict[str, int]]]:
        """(area, {colour: bricks seen}) of each row behind the destination that the robot's
        views show short of some colour (module doc), found since the last call: the latest
        whole view, at every look (once a second) while the row stays so."""
        return self._row_watch.found()

    @classmethod
    def from_params(
        cls, skills: Skills, params: Mapping[str, str], rng: np.random.Generator
    ) -> Collect:
        """Build from the executive's world-level parameters {item, source, destination}."""
        need = ("item", "source", "destination")
        missing = [k for k in need if k not in params]
        extra = sorted(set(params) - set(need))
        if missing or extra:
            bad = missing[0] if missing else extra[0]
            raise ConfigError(
                f"collect: parameter '{bad}' {'missing' if missing else 'unknown'}; "
                f"parameters: {choices(need)}",
                key=bad,
            )
        return cls(skills, params["item"], params["source"], params["destination"], rng)

    # ------------------------------------------------------------------ tick

    def tick(self) -> Status:
        """Advance one control period; SUCCESS when a brick was delivered this tick."""
        self._clock += 1
        self._since += 1
        if self._watched and self._clock % self._look == 0:
            self._watch_rows()
        phase = self.phase
        if phase is Phase.SEEK:
            return self._seek()
        if phase is Phase.APPROACH:
            return self._approach()
        if phase is Phase.PICK:
            return self._pick()
        if phase is Phase.DELIVER:
            return self._deliver()
        if phase is Phase.PLACE:
            return self._place()
        if phase is Phase.VISIT:
            return self._visit()
        return self._discard()

    def stop(self) -> None:
        """The executive stops this behaviour: halt, keeping any carried brick (module doc)."""
        self.skills.halt()
        self._dropping = False
        self._go(Phase.SEEK)

    # ---------------------------------------------------------------- phases

    def _go(self, phase: Phase) -> None:
        self.phase = phase
        self._since = 0

    def _seek(self) -> Status:
        s = self.skills
        held = s.holding()
        if held is not None:
            if held == self.item:
                return self._start_delivery()
            self._discard_point = None
            self._go(Phase.DISCARD)
            return self._discard()
        if self._since == 1 or self._since % self._look_seek == 0:
            # Only bricks at the source count: those already delivered to a row (seen from the
            # field) must not keep the robot seeking for bricks that are not there. A brick in
            # a row in front of the destination comes first (it blocks the way; module doc).
            where = None if self.source == FIELD else self.source
            seen_now = s.visible_bricks(self._look_for)
            front = [
                b for b in seen_now if b.area in self._front and not self._is_shunned(b.x, b.y)
            ]
            tidy = [
                b
                for b in seen_now
                if not front and self._to_tidy(b, seen_now) and not self._is_shunned(b.x, b.y)
            ]
            self._tidying = bool(tidy)
            self._confirm_at = -1
            takeable = (
                front
                or tidy
                or [
                    b
                    for b in seen_now
                    if b.colour == self.item and b.area == where and not self._is_shunned(b.x, b.y)
                ]
            )
            if takeable:
                seen = takeable[0]
                if not self._tidying:
                    # Bricks to tidy do not hold the robot at the source: after SEEK_PATIENCE
                    # with none to fetch it still goes to look at its row (VISIT), where it sees
                    # the row full if it is.
                    self._last_seen = self._clock
                self._handle = seen.handle
                self._target = (seen.x, seen.y)
                self._go(Phase.APPROACH)
                return self._approach()
            if self._clock - self._last_seen > self._seek_patience:
                self._last_seen = self._clock + self._visit_ticks
                self._go(Phase.VISIT)
                return self._visit()
        if self.source == FIELD:
            x, y, _ = s.pose()
            if self._in_field(x, y):
                self._entry = None
                s.wander(FIELD)
            else:
                if self._entry is None:
                    self._entry = self._field_point()
                # Reaching the entry point leaves the robot inside the field (the point lies
                # >= 0.25 m in, or a quarter of the field); should it not, take another.
                if s.drive_to(*self._entry, tolerance=0.1) is Status.SUCCESS:
                    self._entry = None
        else:
            s.wander(self.source)
        return Status.RUNNING

    def _visit(self) -> Status:
        if self._since > self._visit_ticks or self.skills.holding() is not None:
            self._go(Phase.SEEK)
            return self._seek()
        if self._since == 1:
            self._visits += 1
            self._wait_at = self._visit_point()
        if self.skills.drive_to(*self._wait_at, tolerance=0.3) is Status.SUCCESS:
            self.skills.halt()
            if self._slots and self._since % self._look == 0:
                # In front of the destination: look at its slots (is the job done?), then move
                # on to slots not seen yet, so that one robot's view covers the whole row.
                self._look_at_slots()
                self._observed = len(self._slots) if self._seen_full() else 0
                if self._visits > 1:
                    self._wait_at = self._visit_point()
        return Status.RUNNING

    def _visit_point(self) -> tuple[float, float]:
        """Where to wait in VISIT: on a first visit a random :meth:`_waiting_point`; on later
        ones (the job still looked undone) WAIT_OFFSET [m] in front of the nearest destination
        slot not seen yet, so that the robot's view comes to cover the whole row."""
        unseen = self._unsure() if self._slots else ()
        if self._visits <= 1 or len(unseen) == 0:
            return self._waiting_point()
        x, y, _ = self.skills.pose()
        pts = np.asarray(self._slots)[unseen]
        k = int(np.argmin((pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2))
        area = self.skills.region(self.destination)
        field = self.skills.region(FIELD)
        nx, ny = field.center[0] - area.center[0], field.center[1] - area.center[1]
        norm = max(math.hypot(nx, ny), 1e-9)
        return (
            float(pts[k, 0]) + WAIT_OFFSET * nx / norm,
            float(pts[k, 1]) + WAIT_OFFSET * ny / norm,
        )

    def _waiting_point(self) -> tuple[float, float]:
        """A point to wait at, out of the way: for an area, WAIT_OFFSET [m] in front of it (toward
        the field), at a random place along it; for the field, a random point in it."""
        if self.destination == FIELD:
            return self._field_point()
        area = self.skills.region(self.destination)
        field = self.skills.region(FIELD)
        cx, cy = area.center
        nx, ny = field.center[0] - cx, field.center[1] - cy
        norm = max(math.hypot(nx, ny), 1e-9)
        t = float(self.rng.random()) - 0.5
        w, h = area.size
        ux, uy = (t * w, 0.0) if w >= h else (0.0, t * h)
        return (cx + WAIT_OFFSET * nx / norm + ux, cy + WAIT_OFFSET * ny / norm + uy)

    def _approach(self) -> Status:
        s = self.skills
        if self._since % self._look == 0 and self._confirm_at < 0:  # (the confirmation looks)
            seen = s.visible_bricks(self._look_for)
            target = next((b for b in seen if b.handle == self._handle), None)
            if target is None:
                x, y, _ = s.pose()
                if math.hypot(self._target[0] - x, self._target[1] - y) > s.reach:
                    self._go(Phase.SEEK)  # gone (taken by another robot) or out of view
                    return Status.RUNNING
            elif self._tidying and not self._to_tidy(target, seen):
                return self._leave_be(target)
        if self._since > self._approach_patience:
            self._go(Phase.SEEK)
            return Status.RUNNING
        if s.drive_to(*self._target, tolerance=0.8 * s.reach) is Status.SUCCESS:
            if self._tidying and not self._confirmed():
                return Status.RUNNING
            self._go(Phase.PICK)
            return self._pick()
        return Status.RUNNING

    def _pick(self) -> Status:
        result = self.skills.pick(self._handle)
        if result is Status.RUNNING:
            return Status.RUNNING
        if result is Status.SUCCESS:
            self._forget_slot_at(*self._target)
            if self.skills.holding() != self.item:  # a stray taken out of a row in front
                self._discard_point = None
                self._go(Phase.DISCARD)
                return Status.RUNNING
            return self._start_delivery()
        if self.skills.holding() is None:
            # Could not take it (crowded, out of reach, slipped): pass it over for a while.
            self._shunned.append((*self._target, self._clock + self._blocked_ticks))
        self._go(Phase.SEEK)  # the brick is gone or the grasp slipped: look again
        return Status.RUNNING

    def _start_delivery(self) -> Status:
        if self.destination == FIELD:
            self._target = self._field_point()
        else:
            self._choose_slot()
        self._go(Phase.DELIVER)
        return Status.RUNNING

    def _deliver(self) -> Status:
        s = self.skills
        if self.destination == FIELD:
            if s.drive_to(*self._target, tolerance=0.2) is Status.SUCCESS:
                self._go(Phase.PLACE)
                return self._place()
            if self._since > self._deliver_patience:
                self._target = self._field_point()
                self._since = 0
            return Status.RUNNING
        if self._slot < 0:
            # Every slot believed full: wait in front of the area (out of the way), looking again.
            if self._since % self._visit_ticks == 1:
                self._wait_at = self._waiting_point()
            if s.drive_to(*self._wait_at, tolerance=0.3) is Status.SUCCESS:
                s.halt()
            if self._since % self._look == 0:
                self._look_at_slots()
                self._choose_slot()
            return Status.RUNNING
        if self._since % self._look == 0:
            x, y, _ = s.pose()
            tx, ty = self._target
            if (tx - x) ** 2 + (ty - y) ** 2 < 4.0:
                self._look_at_slots()
                if self._belief[self._slot] == SLOT_OCCUPIED:
                    self._choose_slot()
                    return Status.RUNNING
        if self._since > self._deliver_patience:
            self._blocked_until[self._slot] = self._clock + self._blocked_ticks
            self._choose_slot(randomise=True)
            return Status.RUNNING
        if s.drive_to(*self._target, tolerance=0.9 * s.reach) is Status.SUCCESS:
            self._go(Phase.PLACE)
            return self._place()
        return Status.RUNNING

    def _place(self) -> Status:
        s = self.skills
        if self.destination == FIELD:
            result = s.put_down()
        else:
            result = s.place(self.destination, self._slot)
        if result is Status.RUNNING:
            return Status.RUNNING
        if result is Status.SUCCESS:
            if self.destination != FIELD:
                self._belief[self._slot] = SLOT_OCCUPIED
                self._item_at[self._slot] = self._clock
            self.deliveries += 1
            self._go(Phase.SEEK)
            return Status.SUCCESS
        if self.destination != FIELD:
            self._look_at_slots()
            if self._belief[self._slot] != SLOT_OCCUPIED:
                self._blocked_until[self._slot] = self._clock + self._blocked_ticks
        if s.holding() is None:  # the brick was lost while placing: fetch another
            self._go(Phase.SEEK)
            return Status.RUNNING
        return self._start_delivery()

    def _discard(self) -> Status:
        s = self.skills
        if self._dropping:
            # put_down is multi-tick (a twin arm): keep calling it, no motion skill between.
            result = s.put_down()
            if result is Status.RUNNING:
                return Status.RUNNING
            self._dropping = False
            self._discard_point = None
            if result is Status.SUCCESS or s.holding() is None:
                self._go(Phase.SEEK)
            return Status.RUNNING
        if s.holding() is None:
            self._go(Phase.SEEK)
            return Status.RUNNING
        if self._discard_point is None:
            self._discard_point = self._field_point()
        if s.drive_to(*self._discard_point, tolerance=0.2) is Status.SUCCESS:
            self._dropping = True
            return self._discard()
        if self._since > self._deliver_patience:
            self._discard_point = None
            self._since = 0
        return Status.RUNNING

    # --------------------------------------------------------------- helpers

    @staticmethod
    def _rows_in_front(skills: Skills, destination: str) -> frozenset[str]:
        """Areas between ``destination`` and the field: nearer the field's centre along the
        line from the destination's centre to it, overlapping the destination's span across
        that line. Empty for the field as destination."""
        if destination == FIELD:
            return frozenset()
        dest = skills.region(destination)
        field = np.asarray(skills.region(FIELD).center)
        centre = np.asarray(dest.center)
        normal = field - centre
        normal /= max(float(np.hypot(*normal)), 1e-9)
        across = np.array([-normal[1], normal[0]])
        half = float(np.abs(across) @ (np.asarray(dest.size) / 2))
        out = []
        for name in skills.areas():
            if name == destination:
                continue
            area = skills.region(name)
            offset = np.asarray(area.center) - centre
            ahead = float(offset @ normal)
            side = abs(float(offset @ across))
            reach = half + float(np.abs(across) @ (np.asarray(area.size) / 2))
            if 0.0 < ahead < float(np.hypot(*(field - centre))) and side < reach:
                out.append(name)
        return frozenset(out)

    def _misplaced(self, b: Sighting, seen: list[Sighting]) -> bool:
        """Whether ``b`` is a brick of the item out of place in the rows this action fills
        (``_rows_tidied``): off its row (not seated: pushed into a gap or out in front), or in
        the row behind the destination among more bricks of other colours than of the item
        (that row is full, of another colour, by the time this one is filled), or in that row
        when it holds more bricks than it has slots. Filling a row,
        the robot takes such bricks and delivers them; taking one counts as taking it out of
        the row it is attributed to (a removal the executive sees), so a brick counted when
        placed and then knocked out is not counted twice."""
        if b.area not in self._tidied or b.colour != self.item:
            return False
        if not b.seated:
            return True
        if b.area == self.destination:
            return False
        mine = sum(1 for o in seen if o.area == b.area and o.colour == self.item)
        there = sum(1 for o in seen if o.area == b.area)
        return there - mine > mine or there > len(self.skills.slots(b.area))

    def _to_tidy(self, b: Sighting, seen: list[Sighting]) -> bool:
        """A brick this robot sets right before fetching from the source: a stray of another
        colour in its destination, or a misplaced brick of its item (module doc). Both are
        looked at again from near before the pick, twice (:meth:`_confirmed`)."""
        return self._stray_in_destination(b) or self._misplaced(b, seen)

    def _stray_in_destination(self, b: Sighting) -> bool:
        """A brick of another colour in the row this action fills from the field: it takes a
        slot the item needs and would make the robots believe the row full; it is taken out
        to the field like one in a row in front (module doc)."""
        return bool(self._tidied) and b.area == self.destination and b.colour != self.item

    def _confirmed(self) -> bool:
        """Whether to take the brick to tidy now: it must still look out of place from near
        when the robot arrives and again ``CONFIRM_TIME`` later, the robot halted in between
        (module doc). Otherwise it is left be (SEEK)."""
        if self._confirm_at >= 0 and self._clock < self._confirm_at:
            self.skills.halt()
            return False
        if not self._still_wanted():
            return False
        if self._confirm_at < 0:
            self._confirm_at = self._clock + self._confirm_ticks
            self.skills.halt()
            return False
        self._confirm_at = -1
        return True

    def _still_wanted(self) -> bool:
        """Look again at the brick to tidy (the estimate is finer from near): True if it
        still needs it, now looks like a brick on the floor (it is out of its row either way),
        or is out of view; if it now sits where it belongs in a row, leave it be (SEEK) and
        False."""
        seen = self.skills.visible_bricks(self._look_for)
        target = next((b for b in seen if b.handle == self._handle), None)
        if target is None or target.area is None or self._to_tidy(target, seen):
            return True
        self._leave_be(target)
        return False

    def _leave_be(self, b: Sighting) -> Status:
        """A brick approached to tidy sits where it belongs after all (seen from nearer, or
        set right meanwhile): pass it over for ``BLOCKED_TIME`` and seek again."""
        self._shunned.append((b.x, b.y, self._clock + self._blocked_ticks))
        self._go(Phase.SEEK)
        return Status.RUNNING

    @classmethod
    def _rows_tidied(cls, skills: Skills, destination: str) -> frozenset[str]:
        """The rows whose misplaced bricks of the item a robot filling ``destination`` from the
        field takes (:meth:`_misplaced`): the destination and the row right behind it (the
        nearest area that has the destination in front of it; the base reaches a brick pushed
        back into it without standing on the destination). Empty for an emptying action."""
        if destination == FIELD:
            return frozenset()
        centre = np.asarray(skills.region(destination).center)
        behind = [
            (float(np.hypot(*(np.asarray(skills.region(a).center) - centre))), a)
            for a in skills.areas()
            if a != destination and destination in cls._rows_in_front(skills, a)
        ]
        return frozenset([destination, *([min(behind)[1]] if behind else [])])

    def _is_shunned(self, x: float, y: float) -> bool:
        """Whether (x, y) [m] is a brick recently failed to pick (expired entries dropped)."""
        self._shunned = [e for e in self._shunned if e[2] > self._clock]
        r2 = SHUN_RADIUS**2
        return any((x - sx) ** 2 + (y - sy) ** 2 <= r2 for sx, sy, _ in self._shunned)

    def _in_field(self, x: float, y: float) -> bool:
        lo, hi = self._field_lo, self._field_hi
        return lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]

    def _field_point(self) -> tuple[float, float]:
        """A random point inside the field, kept 0.3 m from its edges where it is large enough."""
        lo, hi = self._field_lo, self._field_hi
        u = self.rng.random(2)
        pts = []
        for k in range(2):
            margin = min(0.3, 0.25 * (hi[k] - lo[k]))
            pts.append(lo[k] + margin + float(u[k]) * (hi[k] - lo[k] - 2 * margin))
        return (pts[0], pts[1])

    def _watch_rows(self) -> None:
        """Count what the robot sees of each watched row now (:class:`RowWatch`)."""
        self._row_watch.look(self._clock)

    def _look_at_slots(self) -> None:
        """Merge what the camera sees of the destination's slots now into the belief (any
        brick) and into when each slot was last seen holding the item."""
        seen = self.skills.slot_states(self.destination)
        mask = seen != SLOT_UNSEEN
        self._belief[mask] = seen[mask]
        item = self.skills.slot_states(self.destination, self.item)
        self._item_at[item == SLOT_OCCUPIED] = self._clock
        self._item_at[item == SLOT_FREE] = NEVER

    def _seen_full(self) -> bool:
        """Every destination slot seen holding a brick of the item at its last sighting, each
        sighting within the skills' sighting lifetime (when they have one)."""
        if not np.all(self._belief == SLOT_OCCUPIED) or np.any(self._item_at == NEVER):
            return False
        return self._full_within is None or bool(
            np.all(self._clock - self._item_at <= self._full_within)
        )

    def _unsure(self) -> np.ndarray:
        """Indices of the slots unseen, or occupied but not seen holding the item recently
        enough to count as full."""
        unsure = self._belief == SLOT_UNSEEN
        not_item = self._item_at == NEVER
        if self._full_within is not None:
            not_item |= self._clock - self._item_at > self._full_within
        unsure |= (self._belief == SLOT_OCCUPIED) & not_item
        return np.flatnonzero(unsure)

    def _forget_slot_at(self, x: float, y: float) -> None:
        """A brick was taken from (x, y) [m]: a destination slot it occupied is unseen again."""
        if not self._slots:
            return
        pts = np.asarray(self._slots)
        k = int(np.argmin((pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2))
        if math.hypot(pts[k, 0] - x, pts[k, 1] - y) <= 2 * SHUN_RADIUS:
            self._belief[k] = SLOT_UNSEEN
            self._item_at[k] = NEVER

    def _choose_slot(self, randomise: bool = False) -> None:
        """Target a slot believed free and not blocked: the nearest, or a random one.

        The nearest is the default; a robot that gave up on a slot (crowding) picks at random.
        """
        free = (self._belief != SLOT_OCCUPIED) & (self._blocked_until <= self._clock)
        cand = np.flatnonzero(free)
        if cand.size == 0:
            # Everything looks full or blocked: forget the blocks, look again later.
            self._blocked_until[:] = 0
            cand = np.flatnonzero(self._belief != SLOT_OCCUPIED)
            if cand.size == 0:
                self._slot = -1
                # every slot seen occupied (recently enough for an observation)
                self._observed = len(self._slots) if self._seen_full() else 0
                return
        self._observed = 0
        if randomise:
            slot = int(cand[self.rng.integers(cand.size)])
        else:
            x, y, _ = self.skills.pose()
            pts = np.asarray(self._slots)[cand]
            d2 = (pts[:, 0] - x) ** 2 + (pts[:, 1] - y) ** 2
            # Prefer slots seen free over unseen ones at the same distance: small bonus.
            d2 -= 0.01 * (self._belief[cand] == SLOT_FREE)
            slot = int(cand[int(np.argmin(d2))])
        self._slot = slot
        self._target = (self._slots[slot][0], self._slots[slot][1])
        self._since = 0
