"""Independent model of an estimator's posterior: uniform prior in θ, scipy's binomial pmf on a dense grid."""
import math

import numpy as np
from scipy.stats import binom


def circuit_law(theta, k, scale=None, good=1):
    """Pr(1) of Q^k A at angle θ, or of Q^k A_s when a diluted circuit's (scale, good) is given:
    sin²((2k+1)θ_s), sin²θ_s = scale·sin²θ (good = 1) or scale·cos²θ (good = 0)."""
    if scale is None:
        return np.sin((2 * k + 1) * theta) ** 2
    inner = np.sin(theta) ** 2 if good else np.cos(theta) ** 2
    return np.sin((2 * k + 1) * np.arcsin(np.sqrt(scale * inner))) ** 2


def dense_posterior(records, points=400_001):
    """(θ grid, normalised weights, a = sin²θ) given (k, shots, ones) or (k, shots, ones, scale, good)
    records."""
    theta = np.linspace(0, math.pi / 2, points)
    log = np.zeros(points)
    for k, m, h, *dilution in records:
        log += binom.logpmf(h, m, circuit_law(theta, k, *dilution))
    w = np.exp(log - log.max())
    w /= w.sum()
    return theta, w, np.sin(theta) ** 2
