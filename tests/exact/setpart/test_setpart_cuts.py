"""Subset-row cuts: separation, the charged labeling against brute force, bounds and certificates."""

from __future__ import annotations

import dataclasses
import itertools
import json

import numpy as np
import pytest
from setpart_cases import long_routes, mixed

from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.setpart import Certificate, VehiclePricer, setpart_bound, verify_certificate
from tetherplan.exact.setpart.cuts import RowCuts, coefficient, memory_of, violated
from tetherplan.exact.setpart.master import Master
from tetherplan.instance import Instance


def test_coefficient_counts_second_visits() -> None:
    assert coefficient((0, 1, 5), (0, 1, 2)) == 1
    assert coefficient((0, 1, 2), (0, 1, 2)) == 1
    assert coefficient((0, 3), (0, 1, 2)) == 0
    assert coefficient((0, 1, 0, 1), (0, 1, 2)) == 2  # a walk counts per visit


def test_a_limited_memory_forgets_outside_it() -> None:
    assert coefficient((0, 5, 1), (0, 1, 2), (0, 1, 2)) == 0  # 5 is outside the memory
    assert coefficient((0, 5, 1), (0, 1, 2), (0, 1, 2, 5)) == 1
    assert coefficient((0, 5, 1), (0, 1, 2)) == 1  # no memory given: every target
    assert coefficient((0, 1, 5, 2, 0), (0, 1, 2), (0, 1, 2)) == 2  # the pairs (0, 1) and (2, 0)
    routes = [(0, 7, 1, 5, 2, 8, 0), (3, 2, 4, 6, 1)]
    mem = memory_of((0, 1, 2), routes)
    assert mem == (0, 1, 2, 4, 6, 7, 8)  # between the charged pairs, not between 1 and 2 of the first
    for route in routes:
        assert coefficient(route, (0, 1, 2), mem) == coefficient(route, (0, 1, 2))


def test_violated_finds_the_fractional_triangle() -> None:
    # three routes of two of {0, 1, 2} at 1/2 each: left side 3/2 > 1
    support = [((0, 1), 0.5), ((1, 2), 0.5), ((0, 2), 0.5), ((3,), 1.0)]
    assert violated(support, 4, set(), 5) == [(0, 1, 2)]
    assert violated(support, 4, {(0, 1, 2)}, 5) == []
    assert violated([((0, 1), 1.0), ((2,), 1.0)], 3, set(), 5) == []  # an integer point violates none


def test_a_cut_row_makes_the_triangle_infeasible() -> None:
    # two twin vehicles (one row, at most 2 routes): the three pairs at 1/2 cover 0, 1, 2
    # fractionally; the cut forbids it
    master = Master(3, 2, [0, 0])
    for route in ((0, 1), (1, 2), (0, 2)):
        master.add(0, route, 1.0)
    assert master.solve().objective == pytest.approx(0.0, abs=1e-9)
    master.add_cut((0, 1, 2))
    sol = master.solve()
    assert sol.objective > 0.1
    assert sol.sigma.shape == (1,) and sol.sigma[0] > 0
    # LP duality with the cut row: sum pi + sum mu - sum sigma is the phase-1 optimum
    assert sol.pi.sum() + sol.mu.sum() - sol.sigma.sum() == pytest.approx(sol.objective, abs=1e-9)


def _charged_best(pricer: VehiclePricer, prize: np.ndarray, t: float, cuts: RowCuts) -> float:
    best = 0.0
    for r in range(1, len(prize) + 1):
        for perm in itertools.permutations(range(len(prize)), r):
            if pricer.duration(perm) <= t:
                best = max(best, float(prize[list(perm)].sum()) - cuts.charge(perm))
    return best


def _pricing_case(seed: int) -> tuple[np.random.Generator, Instance, np.ndarray, float]:
    """One vehicle, 3-7 targets, prizes in [0, 1], a makespan in [2, 14] (and the generator, for more)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 8))
    return rng, mixed(n, 1, seed), rng.uniform(0, 1, n), float(rng.uniform(2, 14))


@pytest.mark.parametrize("seed", range(16))
def test_charged_labeling_against_brute_force(seed: int) -> None:
    rng, inst, prize, t = _pricing_case(seed)
    n = inst.n
    triples = list(itertools.combinations(range(n), 3))
    chosen = [triples[q] for q in rng.choice(len(triples), size=min(len(triples), 5), replace=False)]
    # limited memories on some cuts: the cut's targets plus a random few (None: every target)
    memories = [None if rng.uniform() < 0.4 else (*tri, *rng.choice(n, size=2).tolist()) for tri in chosen]
    cuts = RowCuts.of(n, chosen, rng.uniform(0, 0.8, len(chosen)), memories)
    truth = _charged_best(VehiclePricer(inst, 0), prize, t, cuts)
    exact = VehiclePricer(inst, 0, ng_size=n, bidirectional=False).price(prize, t, -1.0, cuts=cuts)
    assert exact.complete
    assert exact.ub == pytest.approx(truth, abs=1e-9)  # full memory: elementary routes, charged exactly
    for size in (1, 3, n):
        for bidirectional in (False, True):
            for theta, budget in itertools.product((-1.0, 0.5 * truth, 0.99 * truth), (0, 3, 10**8)):
                res = VehiclePricer(inst, 0, ng_size=size, bidirectional=bidirectional).price(
                    prize, t, theta, cuts=cuts, join_budget=budget
                )
                assert res.ub >= max(theta, truth) - 1e-12  # a join cut short stays a bound
                for route, gain in zip(res.routes, res.prizes, strict=True):
                    assert gain == pytest.approx(float(prize[list(route)].sum()) - cuts.charge(route))


def test_subset_rows_keep_the_bound_valid_and_enter_the_proofs() -> None:
    with_cuts = needed = 0
    for inst in long_routes(8, 500):
        opt = solve_brute(inst).makespan
        b = setpart_bound(inst, time_limit=30.0, subset_rows=True)
        assert b.value <= opt * (1 + 1e-9) + 1e-9
        if b.certificate is not None:
            assert b.certificate.makespan == b.value
            assert verify_certificate(inst, b.certificate)
            # small enough for the pricing to complete without the parity-wise test: the proof
            # does not rest on it
            assert verify_certificate(inst, b.certificate, parity=False)
            with_cuts += bool(b.certificate.cuts)
            bare = dataclasses.replace(b.certificate, cuts=(), sigma=(), memories=())
            needed += bool(b.certificate.cuts) and not verify_certificate(inst, bare)
    assert with_cuts > 0  # the cuts took part in some proof
    assert needed > 0  # and some proof needs them: its prizes alone prove nothing


def test_a_certificate_with_malformed_cuts_is_refused() -> None:
    for inst in long_routes(8, 500):
        cert = setpart_bound(inst, time_limit=30.0, subset_rows=True).certificate
        if cert is not None and cert.cuts:
            break
    else:
        pytest.fail("no certificate with cuts")
    assert verify_certificate(inst, cert)
    assert cert.memories and len(cert.memories) == len(cert.cuts)
    again = Certificate.from_dict(json.loads(json.dumps(cert.to_dict())))
    assert again == cert and verify_certificate(inst, again)
    assert not verify_certificate(inst, dataclasses.replace(cert, memories=cert.memories[1:]))
    wide = ((*cert.memories[0], inst.n), *cert.memories[1:])
    assert not verify_certificate(inst, dataclasses.replace(cert, memories=wide))
    negative = (-1.0, *cert.sigma[1:])
    assert not verify_certificate(inst, dataclasses.replace(cert, sigma=negative))
    assert not verify_certificate(inst, dataclasses.replace(cert, sigma=cert.sigma[1:]))
    repeated = ((0, 0, 1), *cert.cuts[1:])
    assert not verify_certificate(inst, dataclasses.replace(cert, cuts=repeated))
    outside = ((0, 1, inst.n), *cert.cuts[1:])
    assert not verify_certificate(inst, dataclasses.replace(cert, cuts=outside))


def test_charges_lower_the_bidirectional_bound_and_a_short_join_says_so() -> None:
    lower = 0
    for seed in range(16):
        _, inst, prize, t = _pricing_case(seed)
        n = inst.n
        triples = list(itertools.combinations(range(n), 3))
        cuts = RowCuts.of(n, triples[:5], np.full(min(5, len(triples)), 0.5))
        pricer = VehiclePricer(inst, 0, ng_size=n)
        assert pricer.bidirectional
        charged, plain = pricer.price(prize, t, -1.0, cuts=cuts), pricer.price(prize, t, -1.0)
        truth = _charged_best(pricer, prize, t, cuts)
        assert truth - 1e-12 <= charged.ub <= plain.ub + 1e-12
        lower += charged.ub < plain.ub - 1e-9
        short = pricer.price(prize, t, -1.0, cuts=cuts, join_budget=0)
        if short.ub > charged.ub + 1e-9:  # the budget ran out and the bound loosened
            assert not short.complete
    assert lower >= 4  # the join charges its pairs (ignoring them would leave the plain bound)


def test_the_last_parity_bit_is_charged() -> None:
    # 62 cuts, only the last charged: the route through its three targets pays once
    n = 9
    inst = mixed(n, 1, 3)
    triples = list(itertools.combinations(range(n), 3))[:62]
    sigma = np.zeros(62)
    sigma[61] = 0.4
    cuts = RowCuts.of(n, triples, sigma)
    route = triples[61]
    assert cuts.charge(route) == pytest.approx(0.4)
    prize = np.zeros(n)
    prize[list(route)] = 1.0
    assert VehiclePricer(inst, 0).duration(route) < 50.0
    # best: all three targets (the others have no prize), charged once; the join may count a
    # target on both halves (a relaxation), so it is only a bound
    exact = VehiclePricer(inst, 0, ng_size=n, bidirectional=False).price(prize, 50.0, -1.0, cuts=cuts)
    assert exact.ub == pytest.approx(2.6, abs=1e-9)
    joined = VehiclePricer(inst, 0, ng_size=n).price(prize, 50.0, -1.0, cuts=cuts)
    assert joined.ub >= 2.6 - 1e-9


def test_columns_after_a_cut_get_their_coefficients() -> None:
    before, after = Master(4, 2, [0, 0]), Master(4, 2, [0, 0])
    routes = [(0, 1), (1, 2), (0, 2), (3,), (0, 1, 0, 2)]  # the walk has coefficient 2 in the cut
    for route in routes:
        before.add(0, route, 1.0, per_visit=True)
    before.add_cut((0, 1, 2))
    after.add_cut((0, 1, 2))
    for route in routes:
        after.add(0, route, 1.0, per_visit=True)
    a, b = before.solve(), after.solve()
    assert a.objective == pytest.approx(b.objective, abs=1e-9)
    assert a.sigma == pytest.approx(b.sigma, abs=1e-9)
    assert coefficient(routes[-1], (0, 1, 2)) == 2


def test_uncharged_grouping_gives_the_plain_join() -> None:
    from tetherplan.exact.setpart.bidir import NO_BUDGET, group_by_parity, join_halves, node_groups
    from tetherplan.exact.setpart.completion import completion_tables
    from tetherplan.exact.setpart.labeling import label_routes

    for seed in range(6):
        _, inst, prize, t = _pricing_case(seed)
        pricer = VehiclePricer(inst, 0, ng_size=2)
        cb_off, cum_w, cum_p = completion_tables(pricer.cost, pricer.service, prize)
        none = RowCuts.none(inst.n)
        out = label_routes(
            pricer.cost, pricer.service, prize, t, pricer.ng_list, pricer.ng_pos, cb_off, cum_w, cum_p,
            -1.0, 0, 10**7, False, t / 2, none.vcuts, none.sigma, none.vmem, True,
        )  # fmt: skip
        node, time, lab_prize, lab_mask, proc_ids, par = out[0], out[2], out[8], out[9], out[10], out[11]
        args = (pricer.cost, node, time, lab_prize, lab_mask, pricer.ng_pos, proc_ids, inst.n, t / 2, t, -1.0)
        plain = join_halves(*args, *node_groups(node, proc_ids, inst.n))
        groups = group_by_parity(node, par, proc_ids, inst.n)
        assert np.array_equal(np.sort(groups[0]), np.sort(proc_ids))  # every processed label, once
        grouped = join_halves(*args, par, np.zeros(1), NO_BUDGET, *groups)
        assert grouped[0] == plain[0]
        assert np.array_equal(grouped[1], plain[1]) and not grouped[4]


def test_parity_wise_dominance_keeps_the_bound_and_drops_labels() -> None:
    from tetherplan.exact.setpart.completion import completion_tables
    from tetherplan.exact.setpart.labeling import label_routes

    fewer = total_on = total_off = 0
    for seed in range(12):
        rng = np.random.default_rng(100 + seed)
        n = int(rng.integers(7, 10))
        inst, prize = mixed(n, 1, seed), rng.uniform(0.2, 1.0, n)
        triples = list(itertools.combinations(range(n), 3))
        chosen = [triples[q] for q in rng.choice(len(triples), size=12, replace=False)]
        memories = [None if rng.uniform() < 0.5 else (*tri, *rng.choice(n, size=2).tolist()) for tri in chosen]
        cuts = RowCuts.of(n, chosen, rng.uniform(0.1, 0.6, len(chosen)), memories)
        for size in (3, n):  # ng-walks, and elementary routes
            pricer = VehiclePricer(inst, 0, ng_size=size, bidirectional=False)
            t = 0.6 * pricer.duration(tuple(range(n)))  # long enough for routes of several targets
            cb_off, cum_w, cum_p = completion_tables(pricer.cost, pricer.service, prize)
            out = [
                label_routes(
                    pricer.cost,
                    pricer.service,
                    prize,
                    t,
                    pricer.ng_list,
                    pricer.ng_pos,
                    cb_off,
                    cum_w,
                    cum_p,
                    -1.0,
                    0,
                    10**7,
                    False,
                    np.inf,
                    cuts.vcuts,
                    cuts.sigma,
                    cuts.vmem,
                    parity,
                )  # fmt: skip
                for parity in (True, False)
            ]
            (ub_on, done_on, labels_on), (ub_off, done_off, labels_off) = (o[5:8] for o in out)
            assert done_on and done_off
            # both exact over the same walks: a valid dominance keeps the best one, charged
            assert ub_on == pytest.approx(ub_off, abs=1e-12)
            if size == n and n <= 7:  # and both are the brute-force optimum (small enough to enumerate)
                assert ub_on == pytest.approx(_charged_best(pricer, prize, t, cuts), abs=1e-9)
            # fewer labels is what the test is for, not a theorem (a dropped label's descendants
            # might have dominated others), so it is counted over the cases
            fewer += labels_on < labels_off
            total_on, total_off = total_on + labels_on, total_off + labels_off
    assert fewer >= 12 and total_on < total_off  # the test fires: parity-equal labels are dropped
