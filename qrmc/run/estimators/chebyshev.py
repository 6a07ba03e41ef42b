"""Chebyshev-AE-style estimator: the largest circuit whose one branch holds the interval.

ChebAE (Rall & Fuller 2023, "Amplitude estimation from quantum signal processing",
Quantum 7, 937) picks, at every step, the highest odd degree n for which the current
confidence interval maps into one monotone piece of the measured Chebyshev polynomial
p = sin²(πnt/2) — any odd n, not one that must grow by a fixed ratio as in IQAE — and
combines the data of all degrees into the interval.  Here the interval is the
posterior's 1 − `alias_risk` HPD of all circuits so far (`GridPosterior`), the piece may
be overrun by `slack` of a branch on either side (0 by default: the overrun folds back
next to the boundary, where one rare outcome moves the posterior most), `shots` shots
are taken per step (1: the smallest steps cost the fewest calls),
and the reported value and interval are those of `bae` (posterior mean, HPD at
`miss_factor` × the miss rate).

Check rounds: whenever more than `check` of the posterior's mass, or more than `share`
of its second moment, lies farther than `gap` hull widths outside the hull, the next
round instead runs the circuit (n no larger than the round's) that best tells all that far
mass from the main mode, per oracle call (`check_target="mass"`, ninth pass; "mode", the
strongest far point alone, left twice as many runs beyond 20 σ/N over 18,000 runs of 10³ and
10⁴ calls; "mass-past-startup": "mode" while the round's n is at most `startup`, studied).
Without them a run that the data pushed to an alias settles there for good, since every
later circuit is chosen around it: a dozen equal coin flips at a = 1/2, or a slow drift
at a = 1e-4 (docs/estimators.md, fourth pass).

Near rounds (tenth pass): where more than `near` (10⁻⁴) of the mass lies beyond `near_gap` (a
quarter) hull widths outside the hull on one side, the round's branch holds the hull stretched by
`near_reach` (0.3) widths on that side (`near_shape="shift"`: moved, not stretched; studied, not
kept).  One rare outcome late in a run (the truth by its branch end) can leave the truth a few
tenths of a hull width outside the hull: too near to be far mass, and beyond the end of every later
branch fitted to the hull, where the data cannot tell it from its mirror inside, so the run ends
20-26 σ/N off (ninth pass, docs/estimators.md).

Eleventh pass: a check round's n is one whose branch holds the hull (`check_hold`; the check
rounds of the ninth pass could put a branch end inside the hull, where one outcome is almost sure
for part of the main mode), and the hull is the 99.5% one (`alias_risk` 5e-3, was 1e-2),
so the truth seldom lies by a branch end of the rule's circuit either (docs/estimators.md).

Startup rounds: while the rule's n is at most `startup` (15), the round runs instead the
n in [n, 3n + 2] with the most expected information per call (`startup_circuit`), since
the rule alone waits at n = 1 for hundreds of shots where a branch end of n = 3 and 5
lies near the truth (a = 0.3: a median 135 of 10³ calls).

`finish` > 1 caps every circuit at the calls left / `finish` (studied, not kept: it costs C).
`fit="mass"` asks one branch to hold 1 − alias_risk of the mass, not the whole hull
(`largest_holding_n`; studied, not kept: no gain at a = 1/2).
`reserve` keeps that fraction of the calls at n = 1, the one circuit without aliases
(the third pass' guard against far aliases, now off by default: the check rounds do
it at a lower price).  `jitter` and `risk_floor` are variants studied and not kept
(same page).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.special import rel_entr

from .angles import HALF_PI, amplitude_from_angle, branch_holds, dilution_efficiency, largest_fitting_n, prob_one
from .base import Budget, CircuitLog, Estimate, Estimator, Sampler
from .posterior import SMALL_BUDGET, GridPosterior, posterior_estimate, small_budget_level, small_budget_note

__all__ = ["ChebyshevAE", "MAX_ROUNDS", "centring_scale", "check_circuit", "diluted_circuit",
           "largest_holding_n", "startup_circuit"]

MAX_ROUNDS = 1_000_000
GOLDEN = (math.sqrt(5) - 1) / 2
CHECK_CANDIDATES = 4096  # above this many odd n, check rounds try a geometric subset
CHECK_POINTS = 512  # far grid points a mass check weighs


def check_circuit(post: GridPosterior, t_lo: float, t_hi: float, n_top: float, threshold: float,
                  gap: float, share: float = 1.0, target: str = "mode",
                  hold: tuple[float, float] | None = None) -> int | None:
    """The n of a check round, or None when at most `threshold` of the mass lies far outside the
    hull and that mass makes at most `share` of the posterior's second moment.

    Far: more than `gap` hull widths outside [t_lo, t_hi].  target="mode": the round tests the
    highest far point against the main mode's mean with the odd n <= n_top that maximises the
    smaller of the two Bernoulli KL divergences per oracle call, so it gains evidence whichever
    of the two is true.  target="mass": against all the far mass at once, with the n whose
    mass-weighted Bhattacharyya coefficient (the factor by which one shot shrinks the odds of
    the far mass against the main mode, in the Chernoff sense) falls fastest per oracle call;
    the far mass is seldom one point, and a test against its highest one leaves the odds of
    the rest almost as they were (docs/estimators.md, ninth pass).  `hold` = (t_lo, t_hi): only n
    one of whose monotone branches holds that interval (n = 1 always does), so that no branch end
    of a check round lies inside the main mode, where the truth may sit and one outcome is almost
    sure (eleventh pass)."""
    mass, t_alt, far_share, t_main = post.far_mode(t_lo, t_hi, gap)
    if mass <= threshold and far_share <= share:
        return None
    top = max(1, int(n_top))
    if top < 2 * CHECK_CANDIDATES:
        ns = np.arange(1, top + 1, 2, dtype=float)
    else:
        ns = np.unique(np.floor(np.geomspace(1, top, CHECK_CANDIDATES) / 2) * 2 + 1)
    if hold is not None:
        ns = ns[branch_holds(ns, *hold)]  # the rule's own test (largest_fitting_n), without slack
    pm = prob_one((ns - 1) / 2, t_main)
    if target == "mass":
        index = post.far_points(t_lo, t_hi, gap)
        if index.size > CHECK_POINTS:  # the heaviest points carry the far mass
            index = index[np.argsort(post.w[index])[-CHECK_POINTS:]]
        wf = post.w[index] / post.w[index].sum()
        pa = prob_one((ns[:, None] - 1) / 2, post.t[index][None, :])
        bc = np.sqrt(pm[:, None] * pa) + np.sqrt((1 - pm[:, None]) * (1 - pa))
        score = -np.log(np.clip(bc @ wf, 1e-300, 1.0)) / ns
    else:
        pa = prob_one((ns - 1) / 2, t_alt)
        kl_ma = rel_entr(pm, pa) + rel_entr(1 - pm, 1 - pa)
        kl_am = rel_entr(pa, pm) + rel_entr(1 - pa, 1 - pm)
        score = np.minimum(kl_ma, kl_am) / ns
    best = int(np.argmax(score))
    return int(ns[best]) if score[best] > 0 else None


def near_hull(post: GridPosterior, t_lo: float, t_hi: float, threshold: float, near_gap: float,
              reach: float, shape: str = "stretch") -> tuple[float, float]:
    """The interval a round's branch should hold: the hull, moved out by `reach` hull widths on
    each side where more than `threshold` of the mass lies beyond `near_gap` widths outside it
    ("stretch": that end moves; "shift": the whole hull moves, when one side only)."""
    width = t_hi - t_lo
    low = post.cdf_t(t_lo - near_gap * width) > threshold
    high = 1.0 - post.cdf_t(t_hi + near_gap * width) > threshold
    if shape == "shift" and low != high:
        step = -reach * width if low else reach * width
        return max(0.0, t_lo + step), min(1.0, t_hi + step)
    return (max(0.0, t_lo - reach * width) if low else t_lo), (min(1.0, t_hi + reach * width) if high else t_hi)


def largest_holding_n(post: GridPosterior, risk: float, cap: float, n_floor: int = 3,
                      hull: tuple[float, float] | None = None) -> int | None:
    """Largest odd n in [n_floor, cap] one of whose monotone branches holds 1 − risk of the
    posterior's mass (the branch around the median), or None.

    The hull rule asks the whole 1 − risk hull to fit, so each side keeps about risk/2: a hull
    off the branch's centre (always so at a = 1/2, where every odd n centres its branch)
    fails although the far side has mass to spare.  `hull`: post.hpd_t(1 − risk), when known."""
    lo, hi = hull if hull is not None else post.hpd_t(1 - risk)
    width = hi - lo
    n_max = int(min(cap, 1.0 / width if width > 0 else math.inf, 2.0**52))
    n_top = n_max if n_max % 2 == 1 else n_max - 1
    median = float(post.t[np.searchsorted(np.cumsum(post.w), 0.5)])
    while n_top >= n_floor:
        ns = np.arange(n_top, max(n_floor, n_top - 16384) - 1, -2, dtype=float)
        b = np.floor(ns * median)
        inside = post.cdf_t((b + 1) / ns) - post.cdf_t(b / ns)
        fits = inside >= 1 - risk
        if fits.any():
            return int(ns[np.argmax(fits)])
        n_top = int(ns[-1]) - 2
    return None


def centring_scale(n: int, t_lo: float, t_hi: float, good: int, floor: float, margin: float,
                   place: str = "centre") -> float | None:
    """The scale in [floor, 1) that puts the middle of n·[t_lo, t_hi], mapped to the diluted angle
    t_s, on the nearest branch centre below its undiluted place, if the hull then lies inside that
    branch with `margin` (of a branch) to spare at each end; else None.

    Scaling down moves every diluted angle down, so the centre below is the nearest one reached;
    good = 0 dilutes 1 − a, which moves t the other way, so the two together reach the nearer of
    the centres on either side."""
    # diluted_angle of the two ends, its first step (the amplitudes) taken once: the bisection
    # calls this ~60 times per candidate, and the values are diluted_angle's to the last bit
    amps = amplitude_from_angle(np.array([t_lo, t_hi]) if good else 1.0 - np.array([t_lo, t_hi]))

    def ends(scale):
        x = scale * amps  # within [0, 1]: angle_from_amplitude's clip would change nothing
        lo, hi = n * (np.arctan2(np.sqrt(x), np.sqrt(1.0 - x)) / HALF_PI)
        return (lo, hi) if lo <= hi else (hi, lo)

    if place == "centre":
        def level(scale):
            return sum(ends(scale)) / 2
        target = math.floor(level(1.0) - 0.5) + 0.5
        branch = math.floor(target)
    else:  # "edge": the least dilution that brings the hull's top down to its branch's end
        def level(scale):
            return ends(scale)[1]
        branch = math.floor(ends(1.0)[0])
        target = branch + 1 - margin
    if target < 0.5 or level(floor) > target:
        return None
    low, high = floor, 1.0
    for _ in range(64):  # bisection: every diluted angle rises with the scale
        mid = (low + high) / 2
        if mid in (low, high):
            break  # adjacent floats: no later step moves low
        if level(mid) > target:
            high = mid
        else:
            low = mid
    if low > 1.0 - 1e-12:
        return None  # already in place: Q^k A (or its complement) itself
    x, y = ends(low)
    return low if x >= branch + margin and y <= branch + 1 - margin else None


def diluted_circuit(post: GridPosterior, t_lo: float, t_hi: float, n_rule: int, cap: float, floor: float,
                    margin: float, tries: int, place: str = "centre") -> tuple[int, float, int]:
    """(n, scale, good): the circuit with the most information per call among the round's own
    Q^{(n_rule−1)/2} A (scale 1, good 1: the rule's n, or a startup round's, which may straddle a
    branch end) and diluted circuits Q^k A_s of the `tries` largest odd n above n_rule, each at the
    scale that centres its branch on the hull [t_lo, t_hi] (so that branch holds the hull).

    Every odd n centres its branch of Q^k A on a = 1/2 (t = 1/2), so there the rule's n is set by how
    far the posterior lies from 1/2; a diluted circuit's branch can be centred anywhere."""
    width = t_hi - t_lo
    top = int(min(cap, 1.0 / width if width > 0 else cap, 2.0**50))
    top = top if top % 2 else top - 1
    mean = post.mean()
    best = (float(n_rule), n_rule, 1.0, 1)
    for n in range(top, max(n_rule, top - 2 * tries), -2):
        if n <= best[0]:
            break  # efficiency <= 1: no smaller n can beat the best so far
        for good in (1, 0):
            scale = centring_scale(n, t_lo, t_hi, good, floor, margin, place)
            if scale is not None:
                score = n * dilution_efficiency(scale, good, mean)
                if score > best[0]:
                    best = (score, n, scale, good)
    return best[1], best[2], best[3]


def startup_circuit(post: GridPosterior, n_rule: int, cap: float, shots: int = 1) -> int:
    """The odd n in [n_rule, 3·n_rule + 2] (and <= cap) with the largest expected information
    per oracle call, log(Var[a] / E[Var[a] after a round of `shots` shots]) / n.

    While the hull is wide the branch rule waits at small n for a long time: at a = 0.3 its
    first n above 1 is mostly 7 (t = 0.37 lies near a branch end of n = 3 and of n = 5),
    after a median 135 shots at n = 1 (150 seeds, 10³ calls).  A slightly larger circuit
    that straddles a branch end only leaves a near alias, which the next shots tell apart."""
    ns = np.arange(n_rule, int(min(3 * n_rule + 2, cap)) + 1, 2, dtype=float)
    var = post.variance()
    if ns.size < 2 or not var > 0:
        return n_rule
    # The lookahead costs (shots + 1) × candidates × grid: beyond 64 shots the ranking is
    # that of 64 shots.
    after = np.clip(post.expected_variance_shots(ns, min(int(shots), 64)), var * 1e-12, var)
    gain = np.log(var / after) / ns
    # No candidate informative (gains at the grid's discretisation level, ~1e-7): keep the
    # rule's n, the cheapest.
    return int(ns[int(np.argmax(gain))]) if gain.max() > 1e-5 else n_rule


class ChebyshevAE(Estimator):
    """Largest odd n whose monotone branch holds the posterior's 1 − alias_risk hull, with check rounds."""

    name = "chebae"
    # 2: check rounds (fourth pass), 3: startup rounds (fifth), 4: diluted circuits (eighth),
    # 5: check rounds against all the far mass (ninth), 6: near rounds (tenth),
    # 7: check rounds whose branch holds the hull, the 99.5% hull (eleventh)
    design = 7

    def __init__(self, shots: int = 1, alias_risk: float = 5e-3, points: int = 1024,
                 miss_factor: float = 0.5, jitter: float = 0.0, risk_floor: float | None = None,
                 reserve: float = 0.0, check: float | None = 1e-4, gap: float = 0.5,
                 slack: float = 0.0, share: float = 0.03, finish: float = 1.0,
                 startup: int = 15, fit: str = "hull", dilute: bool = True, dilute_floor: float = 0.8,
                 margin: float = 0.0, tries: int = 8, place: str = "centre", check_target: str = "mass",
                 near: float | None = 1e-4, near_gap: float = 0.25, near_reach: float = 0.3,
                 near_shape: str = "stretch", check_hold: bool = True):
        if shots < 1 or points < 64 or not 0 < alias_risk < 1 or not 0 < miss_factor <= 1:
            raise ValueError("need shots >= 1, points >= 64, 0 < alias_risk < 1, 0 < miss_factor <= 1")
        if not 0 <= jitter < 1:
            raise ValueError("jitter must lie in [0, 1)")
        if risk_floor is not None and not 0 < risk_floor <= alias_risk:
            raise ValueError("risk_floor must lie in (0, alias_risk] (or be None)")
        if not 0 <= reserve < 1:
            raise ValueError("reserve must lie in [0, 1)")
        if check is not None and not 0 < check < 1:
            raise ValueError("check must lie in (0, 1) (or be None: no check rounds)")
        if not gap >= 0 or not 0 <= slack < 0.5 or not 0 < share <= 1:
            raise ValueError("need gap >= 0, 0 <= slack < 0.5 and 0 < share <= 1")
        if not finish >= 1:
            raise ValueError("finish must be >= 1")
        self.shots, self.alias_risk = int(shots), float(alias_risk)
        self.points, self.miss_factor = int(points), float(miss_factor)
        self.jitter, self.risk_floor, self.reserve = float(jitter), risk_floor, float(reserve)
        self.check = None if check is None else float(check)
        self.gap, self.slack, self.share = float(gap), float(slack), float(share)
        self.finish = float(finish)
        if not startup >= 0:
            raise ValueError("startup must be >= 0")
        self.startup = int(startup)
        if fit not in ("hull", "mass"):
            raise ValueError("fit must be 'hull' or 'mass'")
        self.fit = fit
        if not isinstance(dilute, bool) or not 0 < dilute_floor < 1 or not 0 <= margin < 0.5 \
                or isinstance(tries, bool) or int(tries) != tries or tries < 1:
            raise ValueError("need dilute a bool, 0 < dilute_floor < 1, 0 <= margin < 0.5 and a whole tries >= 1")
        self.dilute, self.dilute_floor, self.margin, self.tries = dilute, float(dilute_floor), float(margin), int(tries)
        if place not in ("centre", "edge"):
            raise ValueError("place must be 'centre' or 'edge'")
        self.place = place
        if check_target not in ("mode", "mass", "mass-past-startup"):
            raise ValueError("check_target must be 'mode', 'mass' or 'mass-past-startup'")
        self.check_target = check_target
        if near is not None and not 0 < near < 1 or not 0 <= near_gap or not 0 < near_reach <= 1 \
                or near_shape not in ("stretch", "shift"):
            raise ValueError("need near in (0, 1) (or None), near_gap >= 0, 0 < near_reach <= 1 and near_shape "
                             "'stretch' or 'shift'")
        self.near, self.near_gap = (None if near is None else float(near)), float(near_gap)
        self.near_reach, self.near_shape = float(near_reach), near_shape
        if not isinstance(check_hold, bool):
            raise ValueError("check_hold must be a bool")
        self.check_hold = check_hold

    def estimate(self, sampler: Sampler, budget: Budget) -> Estimate:
        log = CircuitLog(sampler, budget)
        post = GridPosterior(self.points)
        level = 1 - budget.alpha * self.miss_factor
        # Below SMALL_BUDGET calls the 97.5% HPD under-covers (0.945 at 10² calls, a = 1/2;
        # 0.932 at epsilon 0.1, a = 0.3): report, and stop on, the 99.5% one there.
        small = small_budget_level(budget.confidence)
        n_used, at_one = 1, 0
        # Samplers without diluted circuits (a user's own) get the fifth pass' design.
        diluting = self.dilute and callable(getattr(sampler, "sample_diluted", None))
        for step in range(MAX_ROUNDS):
            left = log.remaining()
            if left < 1:
                break
            risk = self.alias_risk
            if self.risk_floor is not None:
                # An alias taken at n costs an error ~1/n: hold small-n steps stricter.
                risk = min(risk, self.risk_floor * n_used)
            lo, hi = post.hpd_t(1 - risk)
            # The branch holds [f_lo, f_hi]; check rounds look outside the hull itself.
            f_lo, f_hi = (lo, hi) if self.near is None else near_hull(
                post, lo, hi, self.near, self.near_gap, self.near_reach, self.near_shape)
            # finish > 1: leave room for that many rounds of the last circuit, so one
            # rare outcome at the end can still be corrected.
            cap = max(min(left / (self.shots * self.finish), post.max_n()), 1.0)
            if self.jitter:
                # Cap n at a fraction 1 − jitter·u of the largest fitting n, u a golden-ratio
                # sequence (deterministic), so successive n do not share aliases.
                top = largest_fitting_n(f_lo, f_hi, cap, self.slack) or 1
                cap = max(1.0, top * (1 - self.jitter * ((step * GOLDEN) % 1.0)))
            if self.fit == "mass":
                n = largest_holding_n(post, risk, cap, hull=(lo, hi)) or 1
            else:
                n = largest_fitting_n(f_lo, f_hi, cap, self.slack) or 1  # n = 1 holds any hull
            if n <= self.startup:
                n = startup_circuit(post, n, cap, self.shots)
            shots = self.shots
            scale, good = 1.0, 1
            target = self.check_target
            if target == "mass-past-startup":  # studied, not kept (ninth pass)
                target = "mass" if n > self.startup else "mode"
            checked = None if self.check is None else check_circuit(
                post, lo, hi, n, self.check, self.gap, self.share, target, (lo, hi) if self.check_hold else None)
            if checked is not None:
                n = checked
            else:
                if diluting and n > self.startup:  # the round's n: the rule's or a startup round's
                    n, scale, good = diluted_circuit(post, f_lo, f_hi, n, cap, self.dilute_floor, self.margin,
                                                     self.tries, self.place)
                if n > 1 and self.reserve:
                    # Keep a fraction of the calls at n = 1, which has no aliases; the deficit
                    # is taken in one round.
                    short = self.reserve * (log.oracle_calls + n * shots) - at_one
                    if short > 0:
                        n, shots, scale, good = 1, max(shots, math.ceil(short)), 1.0, 1
            k = (n - 1) // 2
            shots = log.affordable_shots(k, shots)
            if shots < 1:
                k, shots, scale, good = 0, log.affordable_shots(0, self.shots), 1.0, 1  # the rest at n = 1
            post.add(k, shots, log.run(k, shots, scale, good), scale, good)
            n_used = max(n_used, 2 * k + 1)
            at_one += shots if k == 0 else 0
            if budget.epsilon is not None:
                low, high = post.hpd(level if log.oracle_calls >= SMALL_BUDGET else small)
                if budget.reached((high - low) / 2):
                    break
        if log.oracle_calls < SMALL_BUDGET:
            note = small_budget_note(self.name, log.oracle_calls, budget.confidence)
            return posterior_estimate(post, log, small, self.name, (note,))
        return posterior_estimate(post, log, level, self.name)
