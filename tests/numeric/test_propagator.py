"""The Taylor propagator tables: truncation against higher order, and exact invariants."""

import math

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.numeric.engine.propagator import ORDER, build_tables


def _at_h(tab, K):
    s = tab.h ** np.arange(K + 1)
    return np.einsum("k,rjkab->rjab", s, tab.phi_t), np.einsum("k,rjkqab->rjqab", s, tab.resp_t)


@pytest.mark.parametrize("seed", range(6))
def test_order_is_enough_over_a_wide_parameter_range(seed):
    rng = np.random.default_rng(seed)
    p = GearParams(xi=rng.uniform(0, 0.5), k1=rng.uniform(0, 0.95), omega=rng.uniform(0.1, 3.0))
    lo, hi = build_tables(p), build_tables(p, order=22)
    (pa, ra), (pb, rb) = _at_h(lo, ORDER), _at_h(hi, 22)
    assert np.max(np.abs(pa - pb)) < 5e-15
    assert np.max(np.abs(ra - rb)) < 5e-15


def test_step_determinant_is_exp_minus_2xi_h():
    p = GearParams(xi=0.3, k1=0.5, omega=1.7)
    tab = build_tables(p)
    phi, _ = _at_h(tab, ORDER)
    det = phi[..., 0, 0] * phi[..., 1, 1] - phi[..., 0, 1] * phi[..., 1, 0]
    assert np.max(np.abs(det / math.exp(-2 * p.xi * tab.h) - 1)) < 1e-14


# --------------------------------------------------------------------------- the compiled recursion


def _einsum_tables(A, B):
    """The propagator's recursion as it was before the compiled kernel: an einsum over all
    regions and sub-steps, order by order (kept here as the reference the kernel must equal)."""
    R, Q, d = A.shape[0], A.shape[1], A.shape[2]
    M, order = B.shape[0], B.shape[2] - 1
    Am = np.einsum("jqm,rqab->rjmab", B, A)
    Z = np.zeros((R, M, order + 1, d, d * (Q + 1)))
    for i in range(d):
        Z[:, :, 0, i, i] = 1.0
    eye = np.eye(d)
    for k in range(order):
        acc = np.einsum("rjmab,rjmbc->rjac", Am[:, :, : k + 1], Z[:, :, k::-1])
        for q in range(Q):
            acc[:, :, :, d + d * q: 2 * d + d * q] += B[None, :, q, k, None, None] * eye
        Z[:, :, k + 1] = acc / (k + 1)
    phi_t = np.ascontiguousarray(Z[..., 0:d])
    resp_t = np.ascontiguousarray(np.stack([Z[..., d + d * q: 2 * d + d * q] for q in range(Q)], axis=3))
    return phi_t, resp_t


def _bearing():
    from gearsym.physical.files import EXAMPLES, load_model

    return load_model(EXAMPLES / "bearing_clearance.toml")


def _basis(model, tab):
    from gearsym.numeric.engine.propagator import _basis_taylor

    Q = tab.A.shape[1]
    return _basis_taylor(model.omega, tab.t_off + tab.h * np.arange(tab.steps), tab.order, (Q - 1) // 2)


def _models():
    """Name -> a function giving the model (built when a test uses it)."""
    from gearsym.model.convert import as_model

    from general_models import three_harmonic_model, two_element_model

    return {"paper": lambda: as_model(GearParams()),
            "paper_wide": lambda: as_model(GearParams(xi=0.3, k1=0.5, omega=1.7)),
            "three_harmonic": three_harmonic_model, "two_element": two_element_model, "bearing": _bearing}


@pytest.mark.parametrize("name", ["paper", "paper_wide", "three_harmonic", "two_element", "bearing"])
@pytest.mark.parametrize("kw", [{}, {"t_off": 0.37, "steps": 17, "order": 9}])
def test_tables_have_the_einsum_recursions_bytes(name, kw):
    """The compiled recursion leaves out products with a zero factor and nothing else: the
    tables are the einsum's, byte for byte (so every downstream result is unchanged)."""
    model = _models()[name]()
    tab = build_tables(model, **kw)
    phi_t, resp_t = _einsum_tables(tab.A, _basis(model, tab))
    assert tab.phi_t.tobytes() == phi_t.tobytes()
    assert tab.resp_t.tobytes() == resp_t.tobytes()


@pytest.mark.parametrize("seed", range(3))
def test_kernel_equals_einsum_on_dense_and_sparse_random_harmonics(seed):
    """Random A (five harmonics, d = 4) with random exact zeros, and a zero harmonic row:
    the zero-skipping pattern must hold for any sparsity, not only a clearance model's."""
    from gearsym.numeric.engine.propagator import _basis_taylor
    from gearsym.numeric.engine.taylor import taylor_tables

    rng = np.random.default_rng(seed)
    R, Q, d, M, K = 3, 5, 4, 11, 12
    A = rng.standard_normal((R, Q, d, d)) * (rng.random((R, Q, d, d)) < 0.6)
    A[1, 1:] = 0.0  # a region with no time-varying part
    A[2, 0] = -A[2, 0]  # -0.0 entries as well
    B = _basis_taylor(rng.uniform(0.2, 2.0), rng.uniform(0, 1) + 0.3 * np.arange(M), K, (Q - 1) // 2)
    phi_t, resp_t = np.empty((R, M, K + 1, d, d)), np.empty((R, M, K + 1, Q, d, d))
    taylor_tables(B, A, phi_t, resp_t)
    ref_phi, ref_resp = _einsum_tables(A, B)
    assert phi_t.tobytes() == ref_phi.tobytes()
    assert resp_t.tobytes() == ref_resp.tobytes()


@pytest.mark.parametrize("name", ["paper", "bearing"])
def test_step_maps_match_a_dop853_solve_of_each_regions_field(name):
    """x(t_j + s) = Phi(s) y + sum_q R_q(s) W_q against DOP853 (rtol 1e-13) on the field itself
    (``CompiledModel.field``: no harmonic split, no Taylor series), for every region, at s = h/2
    and s = h of three sub-steps, from y = 0 and y = e_i (which give Phi column by column)."""
    from scipy.integrate import solve_ivp

    from gearsym.codegen import compiled

    model = _models()[name]()
    cm = compiled(model)
    tab = build_tables(model, t_off=0.2)
    W = cm.tables(model)[1]
    R, M, d = tab.phi_t.shape[0], tab.steps, tab.phi_t.shape[3]
    starts = np.vstack([np.zeros(d), np.eye(d)])  # (d + 1, d)
    worst = 0.0
    for r in range(R):
        def rhs(t, y, r=r):
            return np.concatenate([cm.field(r, t, x, model) for x in y.reshape(d + 1, d)])

        for j in (0, M // 3, M - 1):
            t0 = tab.t_off + j * tab.h
            sol = solve_ivp(rhs, (t0, t0 + tab.h), starts.ravel(), method="DOP853", rtol=1e-13, atol=1e-15,
                            t_eval=[t0 + tab.h / 2, t0 + tab.h])
            for i, s in enumerate((tab.h / 2, tab.h)):
                pw = s ** np.arange(tab.order + 1)
                phi = np.einsum("k,kab->ab", pw, tab.phi_t[r, j])
                c = np.einsum("k,kqab,qb->a", pw, tab.resp_t[r, j], W[r])
                got = (starts @ phi.T) + c  # row i: Phi e_i + c
                worst = max(worst, float(np.max(np.abs(got - sol.y[:, i].reshape(d + 1, d)))))
    assert worst < 3e-14  # measured 5e-15 (paper), 6e-15 (bearing); order-10 tables give 4e-13, 8e-14


def _spectral_rate_per_sample(model, samples=48):
    """The spectral rate as it was computed before (one einsum and one eigvals per sample time)."""
    from gearsym.codegen import compiled

    A, _ = compiled(model).tables(model)
    H = (A.shape[1] - 1) // 2
    w = model.omega
    rho = 0.0
    for t in np.linspace(0.0, 2.0 * math.pi / w, samples, endpoint=False):
        beta = [1.0]
        for m in range(1, H + 1):
            beta += [math.cos(m * w * t), math.sin(m * w * t)]
        At = np.einsum("q,rqab->rab", np.asarray(beta), A)
        rho = max(rho, float(np.abs(np.linalg.eigvals(At)).max()))
    return rho


@pytest.mark.parametrize("example", ["bearing_clearance.toml", "idler.toml"])
def test_spectral_rate_is_the_per_sample_loops_number(example):
    """All samples in one eigvals call, each distinct matrix once: the same float (so the same M)."""
    from gearsym.physical.files import EXAMPLES, load_model
    from gearsym.numeric.engine.propagator import _spectral_rate

    model = load_model(EXAMPLES / example)
    for w in (model.omega, 0.23, 1.37, 2.9):
        m = model.with_(omega=w)
        assert _spectral_rate(m) == _spectral_rate_per_sample(m)


def test_table_cache_is_bounded_in_bytes_and_entries():
    """Ten bearing-example omegas (30 MB each) stay under the byte bound, seventy paper omegas
    under the entry bound; the newest entry is kept and a repeat is the same object."""
    from gearsym.model.convert import as_model
    from gearsym.numeric.engine import propagator as P

    bearing = _bearing()
    for i in range(10):
        tab = build_tables(bearing.with_(omega=0.6 + 0.01 * i))
    assert 0 < P._cached_bytes() <= P.CACHE_BYTES
    assert build_tables(bearing.with_(omega=0.69)) is tab
    paper = as_model(GearParams())
    for i in range(70):
        tab = build_tables(paper.with_(omega=0.5 + 0.001 * i))
    assert len(P._TABLES) <= P.CACHE_ENTRIES
    assert build_tables(paper.with_(omega=0.569)) is tab
