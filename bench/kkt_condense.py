"""Eliminate the slack and inequality-multiplier rows from a KKT matrix dumped by LdlSolver, to
judge whether factoring the smaller system would pay (bench/cpp/bench_ldl times both).

Ipopt's augmented system has the blocks [x, s, c, d]: each inequality row d_i is coupled to its
slack s_i by -1, and s_i has only its diagonal Sigma_i. Eliminating s and d leaves
[W + J_d^T E J_d, J_c^T; J_c, -delta_c] with E = (Sigma^-1 + delta_d)^-1 diagonal; its inertia
is the full one less (m_d, m_d).

    MORPHDRONE_DUMP_KKT=/tmp/kkt_opt2 python bench/bench_slalom.py --designs opt2 --repeats 1
    python bench/kkt_condense.py /tmp/kkt_opt2.mtx /tmp/kkt_opt2_condensed.mtx
    build/dev/bench/cpp/bench_ldl /tmp/kkt_opt2_condensed.mtx 41
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.io
import scipy.sparse as sp


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("matrix", help="lower triangle in Matrix Market format (MORPHDRONE_DUMP_KKT)")
    ap.add_argument("out", help="where to write the condensed lower triangle")
    args = ap.parse_args()
    lower = sp.tril(scipy.io.mmread(args.matrix)).tocsc()
    full = (lower + sp.tril(lower, -1).T).tocsr()
    n = full.shape[0]
    # slack rows: the diagonal and a single -1 towards a later (multiplier) row
    pairs = []
    for r in range(n):
        cols = full.indices[full.indptr[r] : full.indptr[r + 1]]
        vals = full.data[full.indptr[r] : full.indptr[r + 1]]
        off = [(c, v) for c, v in zip(cols, vals, strict=True) if c != r]
        if len(cols) == 2 and len(off) == 1 and off[0][1] == -1.0 and off[0][0] > r:
            pairs.append((r, off[0][0]))
    if not pairs:
        raise SystemExit(f"{args.matrix}: no slack rows found; expected Ipopt's [x, s, c, d]")
    s_rows, d_rows = np.array(pairs).T
    n_x, m_d = int(s_rows[0]), len(pairs)
    m_c = n - n_x - 2 * m_d
    diagonal = full.diagonal()
    e = 1.0 / (1.0 / diagonal[s_rows] - diagonal[d_rows])  # the d diagonal is -delta_d
    keep = np.r_[0:n_x, n_x + m_d : n_x + m_d + m_c]
    j_d = full[d_rows][:, :n_x]
    k = full[keep][:, keep].tolil()
    k[:n_x, :n_x] = k[:n_x, :n_x] + j_d.T @ sp.diags(e) @ j_d
    condensed = sp.tril(k.tocsc())
    scipy.io.mmwrite(args.out, condensed)
    print(f"n_x {n_x}, m_c {m_c}, m_d {m_d}: {n} rows -> {condensed.shape[0]}, "
          f"{lower.nnz} -> {condensed.nnz} nonzeros (lower triangle)")  # fmt: skip


if __name__ == "__main__":
    main()
