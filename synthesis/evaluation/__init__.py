"""Held-out objective evaluation of the synthesis models against baselines.

Public API
----------
evaluate_lipjaw
    Leave-one-subject-out RMSE and Pearson r of the lip/jaw CGM and its baselines, and
    parameter recovery on a simulated corpus.
"""

from synthesis.evaluation.lipjaw import evaluate_lipjaw

__all__ = ["evaluate_lipjaw"]
