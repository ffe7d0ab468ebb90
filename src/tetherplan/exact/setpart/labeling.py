"""The pricing kernel: ng-route labeling for the prize-collecting orienteering problem (numba).

One vehicle, its travel times ``cost`` (targets ``0..n-1``, depot ``n``), service times and a
prize ``prize[i] >= 0`` per target.  A label is a path depot -> ... -> ``node`` with its duration
(travel + service so far), its collected prize and its ng-memory (Baldacci, Mingozzi & Roberti,
Oper. Res. 59(5), 2011), stored as a bitmask in the coordinates of the node's neighbourhood
(bit ``b`` is target ``ng_list[node, b]``; bit 0 is the node itself).

Labels are processed in non-decreasing duration (a binary heap), so every label already
processed at a node has a duration no larger than the one being popped: dominance (prize ``>=``,
memory ``subset``) only needs those, and a table ``best[j, s]`` (largest prize of a processed
label at ``j`` whose memory is a subset of ``s``, kept for every ``s`` of the ``2^ng`` masks)
answers it in O(1).  A label whose prize plus a completion bound (fractional
knapsack, :mod:`.completion`) cannot exceed ``theta`` is dropped.

Subset-row cuts (:mod:`.cuts`; Jepsen, Petersen, Spoorendonk & Pisinger, Oper. Res. 56(2),
2008).  Cut ``c`` over three targets charges ``sigma[c] >= 0`` for every second visit of its
targets: a label keeps the parity of its visits per cut (bitmask ``par``; ``vcuts[v]`` the cuts
holding ``v``), and extending to ``v`` pays ``sigma[c]`` for each cut with ``par`` and ``vcuts[v]``
both set; a cut whose memory (:mod:`.cuts`) does not hold ``v`` forgets its parity.  Starting
from an odd parity charges a continuation at most once more per cut than starting from an even
one, and never less.  The completion bound ignores the charges (an upper bound still).  Dominance compares
``p_1 - sum_{c in par_1} sigma[c] >= p_2``: any completion ``e`` charges ``L_1 + e`` at most
``sum_{c in par_1} sigma[c]`` more than ``e`` alone and ``L_2 + e`` no less than ``e`` alone, so
``L_1 + e`` is worth at least ``L_2 + e`` (the ``best`` table stores that charged value).  The
parity-wise test of Jepsen et al. is sharper: ``p_1 - sum_{c in par_1, not in par_2} sigma[c] >= p_2``
suffices, because on a cut where the two parities agree any completion charges both alike (the
same visits and the same resets of the memory), and where only ``L_2``'s is odd it charges ``L_1``
no more.  A second table keeps, per node and memory superset, the processed label of largest
prize and its parities, and a label is also dropped when that one dominates it parity-wise.
Without cuts (``sigma`` all 0) nothing changes.

With ``per_node_cap == 0`` nothing else is dropped and the returned ``ub`` is an upper bound on
the prize of every elementary route of duration ``<= t_max`` (``>= theta``); when ``label_cap``
stops the search early, the heap's labels' bounds are folded into ``ub``, so it stays valid.
With ``per_node_cap > 0`` the search keeps only the first labels of each node, and with ``loose``
a label is dominated by any earlier one of no smaller prize whatever the memories: heuristics
whose routes are real but whose ``ub`` is meaningless.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _knapsack(cap: float, cum_w: np.ndarray, cum_p: np.ndarray) -> float:
    """Fractional knapsack value at capacity ``cap`` from the cumulative breakpoints."""
    if cap <= 0.0:
        return 0.0
    k = cum_w.shape[0] - 1
    if cap >= cum_w[k]:
        return cum_p[k]
    lo, hi = 0, k  # cum_w[lo] <= cap < cum_w[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cum_w[mid] <= cap:
            lo = mid
        else:
            hi = mid
    width = cum_w[hi] - cum_w[lo]
    if width <= 0.0:
        return cum_p[hi]
    return cum_p[lo] + (cap - cum_w[lo]) * (cum_p[hi] - cum_p[lo]) / width


@njit(cache=True)
def _heap_push(keys: np.ndarray, ids: np.ndarray, size: int, key: float, idx: int) -> None:
    i = size
    keys[i] = key
    ids[i] = idx
    while i > 0:
        parent = (i - 1) // 2
        if keys[parent] <= keys[i]:
            break
        keys[parent], keys[i] = keys[i], keys[parent]
        ids[parent], ids[i] = ids[i], ids[parent]
        i = parent


@njit(cache=True)
def _heap_pop(keys: np.ndarray, ids: np.ndarray, size: int) -> int:
    top = ids[0]
    last = size - 1
    keys[0] = keys[last]
    ids[0] = ids[last]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= last:
            break
        child = left
        if left + 1 < last and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[i] <= keys[child]:
            break
        keys[child], keys[i] = keys[i], keys[child]
        ids[child], ids[i] = ids[i], ids[child]
        i = child
    return top


@njit(cache=True)
def _grow_f(a: np.ndarray, size: int) -> np.ndarray:
    out = np.empty(size, dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def cut_charge(bits: np.int64, sigma: np.ndarray) -> float:
    """Sum of ``sigma[c]`` over the set bits ``c`` of ``bits``."""
    total = 0.0
    c = 0
    while bits != 0:
        if bits & 1:
            total += sigma[c]
        bits >>= 1
        c += 1
    return total


@njit(cache=True)
def label_routes(
    cost: np.ndarray,
    service: np.ndarray,
    prize: np.ndarray,
    t_max: float,
    ng_list: np.ndarray,
    ng_pos: np.ndarray,
    cb_off: np.ndarray,
    cum_w: np.ndarray,
    cum_p: np.ndarray,
    theta: float,
    per_node_cap: int,
    label_cap: int,
    loose: bool,
    half: float,
    vcuts: np.ndarray,
    sigma: np.ndarray,
    vmem: np.ndarray,
    parity: bool,
) -> tuple[
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    float,
    bool,
    int,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
]:
    """Run the labeling; see the module docstring.

    ``parity`` adds the parity-wise dominance test to the charged one (module docstring; False
    only to measure what it saves).  ``half`` limits the labels to those whose duration without
    the service at their last target is ``<= half`` (``inf``: no limit); the bidirectional pricing
    (:mod:`.bidir`) joins such halves.

    Returns
    -------
    node, parent, time : ndarray
        The labels created (parent ``-1`` for a first target).
    close_ids, close_prize : ndarray
        Processed labels whose prize exceeds ``theta`` (each closes to a route back to the depot).
    ub : float
        Upper bound on the best route's prize (valid when ``per_node_cap == 0``).
    complete : bool
        False when ``label_cap`` stopped the search (``ub`` then includes the heap's bounds).
    n_labels : int
        Number of labels created.
    prize, mask, proc_ids, par : ndarray
        Every label's prize and ng-memory, the processed (undominated) labels in processing order
        (non-decreasing duration), and every label's subset-row parities.
    """
    n = prize.shape[0]
    depot = n
    slack = 1e-9 * (abs(theta) + 1.0)  # the completion bound must not prune on a rounding error
    cap = 1024 + 2 * n  # the first labels (one per target) always fit
    lab_node = np.empty(cap, dtype=np.int64)
    lab_parent = np.empty(cap, dtype=np.int64)
    lab_time = np.empty(cap, dtype=np.float64)
    lab_prize = np.empty(cap, dtype=np.float64)
    lab_mask = np.empty(cap, dtype=np.int64)
    lab_par = np.empty(cap, dtype=np.int64)  # per subset-row cut, the parity of the visits of its targets
    lab_bound = np.empty(cap, dtype=np.float64)
    heap_keys = np.empty(cap, dtype=np.float64)
    heap_ids = np.empty(cap, dtype=np.int64)
    full = np.int64(1) << ng_list.shape[1]
    # best[j, s]: largest prize of a processed label at j whose memory is a subset of s
    best_sub = np.full((n, full), -np.inf)
    # with charges, also the uncharged prize and the parities of the label of largest prize, for
    # the parity-wise dominance test (module docstring); not in the heuristic ``loose`` mode
    charged = False
    if parity and not loose:
        for c in range(sigma.shape[0]):
            if sigma[c] > 0.0:
                charged = True
    raw_p = np.full((n, full) if charged else (1, 1), -np.inf)
    raw_par = np.zeros((n, full) if charged else (1, 1), dtype=np.int64)
    proc_cnt = np.zeros(n, dtype=np.int64)
    close_ids = np.empty(64, dtype=np.int64)
    close_prize = np.empty(64, dtype=np.float64)
    proc_ids = np.empty(1024, dtype=np.int64)
    n_proc = 0
    n_close = 0
    n_lab = 0
    heap_size = 0
    best = theta
    complete = True

    for j in range(n):
        if prize[j] <= 0.0:
            continue
        t = cost[depot, j] + service[j]
        if t + cost[j, depot] > t_max or t - service[j] > half:
            continue
        bound = prize[j] + _knapsack(t_max - t - cb_off[j], cum_w, cum_p) * (1.0 + 1e-9) + slack
        if bound <= theta:
            continue
        lab_node[n_lab] = j
        lab_parent[n_lab] = -1
        lab_time[n_lab] = t
        lab_prize[n_lab] = prize[j]
        lab_mask[n_lab] = 1
        lab_par[n_lab] = vcuts[j]
        lab_bound[n_lab] = bound
        _heap_push(heap_keys, heap_ids, heap_size, t, n_lab)
        heap_size += 1
        n_lab += 1

    while heap_size > 0:
        if n_lab > label_cap:
            complete = False
            break
        cur = _heap_pop(heap_keys, heap_ids, heap_size)
        heap_size -= 1
        j = lab_node[cur]
        t = lab_time[cur]
        p = lab_prize[cur]
        mk = lab_mask[cur]
        if best_sub[j, full - 1 if loose else mk] >= p:
            continue  # dominated: an earlier (no longer) label at j, prize >=, memory a subset
        par = lab_par[cur]
        if charged and raw_p[j, mk] - cut_charge(raw_par[j, mk] & ~par, sigma) >= p:
            continue  # dominated parity-wise by the earlier label of largest prize
        if per_node_cap > 0 and proc_cnt[j] >= per_node_cap:
            continue
        worth = p - cut_charge(par, sigma)  # what it guarantees to any completion (module docstring)
        sup = full - 1 if loose else mk  # loose: only the full mask is ever queried
        while sup < full:  # every superset of mk now has this label as a candidate dominator
            if best_sub[j, sup] < worth:
                best_sub[j, sup] = worth
            if charged and raw_p[j, sup] < p:
                raw_p[j, sup] = p
                raw_par[j, sup] = par
            sup = (sup + 1) | mk
        proc_cnt[j] += 1
        if n_proc >= proc_ids.shape[0]:
            proc_ids = _grow_f(proc_ids, 2 * n_proc)
        proc_ids[n_proc] = cur
        n_proc += 1
        if p > theta:
            if n_close >= close_ids.shape[0]:
                close_ids = _grow_f(close_ids, 2 * n_close)
                close_prize = _grow_f(close_prize, 2 * n_close)
            close_ids[n_close] = cur
            close_prize[n_close] = p
            n_close += 1
            if p > best:
                best = p
        for v in range(n):
            if v == j or prize[v] <= 0.0:
                continue
            b = ng_pos[j, v]
            if b >= 0 and (mk >> b) & 1:
                continue
            t2 = t + cost[j, v] + service[v]
            if t2 + cost[v, depot] > t_max or t2 - service[v] > half:
                continue
            p2 = p + prize[v] - cut_charge(par & vcuts[v], sigma)
            bound = p2 + _knapsack(t_max - t2 - cb_off[v], cum_w, cum_p) * (1.0 + 1e-9) + slack
            if bound <= theta or (per_node_cap == 0 and bound <= best):
                continue
            m2 = np.int64(1)
            bits = mk
            while bits != 0:
                low = bits & (-bits)
                bb = 0
                while (low >> bb) != 1:
                    bb += 1
                u = ng_list[j, bb]
                b2 = ng_pos[v, u]
                if b2 >= 0:
                    m2 |= np.int64(1) << b2
                bits ^= low
            if best_sub[v, full - 1 if loose else m2] >= p2:
                continue  # dominated by a processed label (its duration is <= t <= t2)
            par2 = (par & vmem[v]) ^ vcuts[v]  # outside a cut's memory its parity is forgotten
            if charged and raw_p[v, m2] - cut_charge(raw_par[v, m2] & ~par2, sigma) >= p2:
                continue  # dominated parity-wise
            if n_lab >= cap:
                cap *= 2
                lab_node = _grow_f(lab_node, cap)
                lab_parent = _grow_f(lab_parent, cap)
                lab_time = _grow_f(lab_time, cap)
                lab_prize = _grow_f(lab_prize, cap)
                lab_mask = _grow_f(lab_mask, cap)
                lab_par = _grow_f(lab_par, cap)
                lab_bound = _grow_f(lab_bound, cap)
                heap_keys = _grow_f(heap_keys, cap)
                heap_ids = _grow_f(heap_ids, cap)
            lab_node[n_lab] = v
            lab_parent[n_lab] = cur
            lab_time[n_lab] = t2
            lab_prize[n_lab] = p2
            lab_mask[n_lab] = m2
            lab_par[n_lab] = par2
            lab_bound[n_lab] = bound
            _heap_push(heap_keys, heap_ids, heap_size, t2, n_lab)
            heap_size += 1
            n_lab += 1

    ub = best
    if not complete:
        for h in range(heap_size):
            if lab_bound[heap_ids[h]] > ub:
                ub = lab_bound[heap_ids[h]]
    return (
        lab_node[:n_lab],
        lab_parent[:n_lab],
        lab_time[:n_lab],
        close_ids[:n_close],
        close_prize[:n_close],
        ub,
        complete,
        n_lab,
        lab_prize[:n_lab],
        lab_mask[:n_lab],
        proc_ids[:n_proc],
        lab_par[:n_lab],
    )
