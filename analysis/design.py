"""The riddle study's design: conditions, factors, questionnaire items and Table 1's layout."""

from __future__ import annotations

from typing import Final, Literal

CONDITIONS: Final[tuple[str, ...]] = ("SS", "SL", "LS", "LL")
"""The four within-subject conditions: agent Speaks or Listens, then Smiles or Laughs."""

ROLE: Final[dict[str, str]] = {"SS": "speaks", "SL": "speaks", "LS": "listens", "LL": "listens"}
"""The agent's role in each condition (first letter)."""

EXPRESSION: Final[dict[str, str]] = {"SS": "smiles", "SL": "laughs", "LS": "smiles", "LL": "laughs"}
"""The agent's expression in each condition (second letter)."""

ITEMS: Final[tuple[str, ...]] = (
    "funny",
    "understood",
    "agent_liking",
    "spontaneous",
    "warm",
    "amusing",
    "stiff",
    "boring",
    "cold",
)
"""Questionnaire items, in questionnaire order."""

ITEM_LABELS: Final[dict[str, str]] = {
    "funny": "Funny",
    "understood": "Understood",
    "agent_liking": "Agent riddle liking",
    "spontaneous": "Spontaneous",
    "warm": "Warm",
    "amusing": "Amusing / amused",
    "stiff": "Stiff",
    "boring": "Boring / bored",
    "cold": "Cold",
}
"""Human-readable item names for tables and plots (the listener wording in the second half)."""

PAIRS: Final[tuple[tuple[str, str], ...]] = (
    ("SL", "SS"),
    ("LL", "LS"),
    ("SS", "LL"),
    ("SS", "LS"),
    ("SL", "LS"),
    ("SL", "LL"),
)
"""The condition pairs (a, b) in the order of the paper's Table 1; differences are a − b."""

TABLE1_COLUMNS: Final[tuple[str, ...]] = (
    "agent_liking",
    "stiff",
    "warm",
    "boring",
    "amusing",
    "cold",
)
"""The items the paper's Table 1 reports, in its column order."""

REQUIRED_COLUMNS: Final[tuple[str, ...]] = ("participant", "condition", "item", "rating")
"""Columns every tidy responses table has."""

OPTIONAL_COLUMNS: Final[tuple[str, ...]] = (
    "order",
    "position",
    "role",
    "expression",
    "riddle",
    "rt_s",
    "answered_at",
)
"""Columns a tidy responses table may have after the required ones."""

RATING_MIN: Final = 1
RATING_MAX: Final = 5

PosthocMethod = Literal["tukey-mv", "tukey-pooled", "holm", "tukey-independent"]
POSTHOC_METHODS: Final[tuple[PosthocMethod, ...]] = (
    "tukey-mv",
    "tukey-pooled",
    "holm",
    "tukey-independent",
)
"""Post-hoc methods for the condition pairs; ``tukey-mv`` is the default (see docs/analysis.md)."""

POSTHOC_DESCRIPTIONS: Final[dict[str, str]] = {
    "tukey-mv": (
        "paired differences, each pair with its own error term (t = mean(d) / (sd(d)/√n), "
        "df = n − 1), Tukey-adjusted over the six pairs with the studentized range distribution "
        '(emmeans model = "multivariate", the afex default)'
    ),
    "tukey-pooled": (
        "the one-way repeated-measures ANOVA's error term for every pair "
        "(t = diff / √(2·MS_error/n), df = (n − 1)(k − 1)), Tukey-adjusted over the six pairs "
        '(emmeans model = "univariate"); not robust to violations of sphericity'
    ),
    "holm": "paired t-tests (df = n − 1), Holm-adjusted over the six pairs",
    "tukey-independent": (
        "Tukey HSD as if the four conditions were independent groups (R's TukeyHSD on "
        "aov(rating ~ condition)); ignores the pairing, shown only for comparison with papers "
        "that used it"
    ),
}
"""One sentence per post-hoc method, for the report's method statement."""

PosthocGate = Literal["none", "anova"]
POSTHOC_GATES: Final[tuple[PosthocGate, ...]] = ("none", "anova")
"""When a pair may get a star: always (``none``), or only in items whose one-way RM-ANOVA is
significant (``anova``: Greenhouse–Geisser p < .05), the paper's "post-hoc analysis on the
significant results" — it holds the familywise false-positive rate of every method at or below
5 % (docs/analysis.md, "Power")."""

GATE_DESCRIPTIONS: Final[dict[str, str]] = {
    "none": "every item's pairs, whatever its ANOVA",
    "anova": (
        "only in items whose repeated-measures ANOVA is significant "
        "(Greenhouse–Geisser p < .05), as in the paper"
    ),
}
"""One phrase per gate, for the report's method statement."""
