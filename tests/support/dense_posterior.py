"""Independent model of an estimator's posterior: uniform prior in θ, scipy's binomial pmf on a dense grid."""
import math

import numpy as np
from scipy.stats import binom


def dense_posterior(records, points=400_001):
    """(θ grid, normalised weights, a = sin²θ) given (k, shots, ones) records."""
    theta = np.linspace(0, math.pi / 2, points)
    log = np.zeros(points)
    for k, m, h in records:
        log += binom.logpmf(h, m, np.sin((2 * k + 1) * theta) ** 2)
    w = np.exp(log - log.max())
    w /= w.sum()
    return theta, w, np.sin(theta) ** 2
