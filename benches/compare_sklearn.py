"""The same work as `imitate learn` (benches/learn.rs), done with scikit-learn + hmmlearn + gmr,
for the speed comparison in BENCHES.md.

    python3 -m venv /tmp/skl && /tmp/skl/bin/pip install scikit-learn hmmlearn gmr
    /tmp/skl/bin/python benches/compare_sklearn.py

Data: like benches/learn.rs, `demos` sequences of `rows` samples of `dim` smooth signals with
noise. Work: GMM by EM (full covariances, k-means init, 5 restarts, tol 1e-6 per sample, at most
500 iterations, the same regularisation) for K = 1..15 with BIC, an HMM over the chosen GMM's
states (only start and transition probabilities learned), GMR on time, and the leave-one-out
recognition threshold (5 more GMM + HMM fits).
"""
import time
import numpy as np
from sklearn.mixture import GaussianMixture
from hmmlearn.hmm import GaussianHMM
from gmr import GMM as GmrGMM


def dataset(demos, rows, dim, seed=42):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, rows)
    seqs = []
    for _ in range(demos):
        amp = 1.0 + 0.1 * rng.random()
        x = np.stack([amp * np.sin((j + 1) * np.pi * t + j) for j in range(dim)], axis=1)
        seqs.append((t, x + 0.01 * rng.standard_normal(x.shape)))
    return seqs


def fit_gmm(X, k, reg, seed=0):
    return GaussianMixture(k, covariance_type="full", n_init=5, tol=1e-6, max_iter=500,
                           reg_covar=reg, init_params="kmeans", random_state=seed).fit(X)


def hmm_over(g, seqs):
    h = GaussianHMM(g.n_components, covariance_type="full", init_params="", params="st", n_iter=200, tol=1e-6)
    h.startprob_ = np.full(g.n_components, 1.0 / g.n_components)
    h.transmat_ = np.full((g.n_components, g.n_components), 1.0 / g.n_components)
    h.means_ = g.means_
    h.covars_ = g.covariances_
    X = np.concatenate([x for _, x in seqs])
    h.fit(X, [len(x) for _, x in seqs])
    return h


def learn(seqs):
    X = np.concatenate([x for _, x in seqs])
    reg = 1e-4 * X.var(axis=0).mean()
    n, d = X.shape
    fits = []
    for k in range(1, 16):
        p = (k - 1) + k * (d + d * (d + 1) // 2)
        if p >= n:
            continue
        g = fit_gmm(X, k, reg)
        fits.append((-g.score(X) * n + p / 2 * np.log(n), k, g))
    _, k, g = min(fits, key=lambda f: f[0])
    h = hmm_over(g, seqs)
    # GMR on time: a joint GMM over [t, x] whose spatial block is the GMM's; time moments from
    # the HMM posteriors.
    T = np.concatenate([t for t, _ in seqs])
    post = np.concatenate([h.predict_proba(x) for _, x in seqs])
    w = post / post.sum(axis=0)
    mu_t = (w * T[:, None]).sum(axis=0)
    means = np.hstack([mu_t[:, None], g.means_])
    covs = []
    for j in range(k):
        dt = T - mu_t[j]
        dx = X - g.means_[j]
        s_tt = (w[:, j] * dt * dt).sum() + reg
        s_tx = (w[:, j, None] * dt[:, None] * dx).sum(axis=0)
        c = np.zeros((d + 1, d + 1))
        c[0, 0] = s_tt
        c[0, 1:] = c[1:, 0] = s_tx
        c[1:, 1:] = g.covariances_[j]
        covs.append(c)
    gmr = GmrGMM(n_components=k, priors=post.sum(axis=0) / len(T), means=means, covariances=np.array(covs))
    gmr.predict(np.array([0]), np.linspace(0, 1, 100)[:, None])
    # Leave-one-out recognition threshold.
    for i in range(len(seqs)):
        rest = seqs[:i] + seqs[i + 1:]
        gi = fit_gmm(np.concatenate([x for _, x in rest]), k, reg, seed=i + 1)
        hi = hmm_over(gi, rest)
        hi.score(seqs[i][1])
    return k


if __name__ == "__main__":
    for demos, rows, dim, reps in [(5, 100, 4, 3), (5, 1000, 7, 1)]:
        seqs = dataset(demos, rows, dim)
        times = []
        for _ in range(reps):
            t0 = time.perf_counter()
            k = learn(seqs)
            times.append(time.perf_counter() - t0)
        print(f"{demos}x{rows}x{dim}: K={k}, best of {reps}: {min(times):.3f} s")
