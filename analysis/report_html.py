"""The self-contained HTML report: method statement, Table 1, result tables, plots, exclusions."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping
from types import SimpleNamespace
from typing import Any

import pandas as pd

from analysis.design import (
    GATE_DESCRIPTIONS,
    ITEM_LABELS,
    PAIRS,
    POSTHOC_DESCRIPTIONS,
    POSTHOC_METHODS,
)
from analysis.mixed_fit import MODEL_LABELS, MixedModels, disagreements
from analysis.study import StudyAnalysis
from analysis.table import cell_text, effect_text, to_html

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto;
       max-width: 72em; color: #222; line-height: 1.45; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { padding: 0.25em 0.7em; border-bottom: 1px solid #e2e2e2; text-align: right; }
th { background: #f4f4f4; } td.text, th.text { text-align: left; }
table.table1 td { text-align: center; } table.table1 td.sig { font-weight: bold; }
table.table1 td.ns { color: #888; }
img { max-width: 100%; } .note { color: #555; font-size: 0.92em; }
h3 { font-size: 1.05em; margin-bottom: 0.2em; } .singular { color: #a33; font-weight: bold; }
table.table1 td[title] { cursor: help; }
"""


def _p(value: float) -> str:
    if math.isnan(value):
        return "–"
    return "< .001" if value < 0.001 else f"{value:.3f}".replace("0.", ".", 1)


def _number(value: float, digits: int = 2) -> str:
    return "–" if math.isnan(value) else f"{value:.{digits}f}"


def _table(header: list[str], rows: list[list[str]], *, text_columns: int = 1) -> str:
    def cell(tag: str, index: int, content: str) -> str:
        css = ' class="text"' if index < text_columns else ""
        return f"<{tag}{css}>{html.escape(content)}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(header))
    body = "\n".join(
        "<tr>" + "".join(cell("td", i, c) for i, c in enumerate(row)) + "</tr>" for row in rows
    )
    return f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody>\n</table>\n"


def _label(item: str) -> str:
    return ITEM_LABELS.get(item, item)


def method_statement(study: StudyAnalysis) -> str:
    """The paragraph saying how every number was computed and which method made the stars."""
    method = study.posthoc_method
    return (
        "<p>Each questionnaire item was analysed separately, with the participants who answered "
        "it in all four conditions (SS, SL: agent speaks and smiles or laughs; LS, LL: agent "
        "listens and smiles or laughs); a participant missing an answer was left out of that "
        "item only. Per item: a one-way repeated-measures ANOVA over the four conditions "
        "(partial η² and generalized η², Mauchly's test of sphericity, Greenhouse–Geisser "
        "corrected p), the "
        "2 (role) × 2 (expression) repeated-measures ANOVA as a supplement, and Friedman's rank "
        "test with Kendall's W.</p>\n"
        f"<p><strong>Table 1's stars come from the <code>{html.escape(method)}</code> post-hoc "
        f"method:</strong> {html.escape(POSTHOC_DESCRIPTIONS[method])}; stars are given "
        f"{html.escape(GATE_DESCRIPTIONS[study.table1.gate])}. Each cell names the "
        "condition with the higher mean; * p &lt; .05, ** p &lt; .01, *** p &lt; .001 "
        "(adjusted), n.s. otherwise. Because the answers are ordinal, the pairs were also "
        "compared by Wilcoxon signed-rank tests (zero differences dropped, Holm-adjusted); "
        "disagreements with the stars are listed below Table 1. Each pair's effect size is "
        "Cohen's d_z (mean difference over the differences' SD) with its exact 95% interval "
        "(noncentral t); hover over a cell of Table 1 to see it, or read the table of effect "
        "sizes.</p>\n"
    )


def _disagreements(study: StudyAnalysis) -> str:
    lines = []
    for item in study.table1.columns:
        result = study.items[item]
        chosen = result.posthoc[study.posthoc_method]
        for (_, t_row), (_, w_row) in zip(
            chosen.iterrows(), result.wilcoxon.iterrows(), strict=True
        ):
            if bool(t_row["stars"]) != bool(w_row["stars"]):
                lines.append(
                    f"{_label(item)}, {t_row['a']}-{t_row['b']}: p = {_p(t_row['p_adj'])} "
                    f"({study.posthoc_method}), Wilcoxon p = {_p(w_row['p_adj'])}"
                )
    if not lines:
        return '<p class="note">The Wilcoxon tests agree with every cell of Table 1.</p>\n'
    items = "".join(f"<li>{html.escape(line)}</li>" for line in lines)
    return f'<p class="note">Cells where the Wilcoxon tests disagree:</p><ul>{items}</ul>\n'


def _records(frame: pd.DataFrame) -> list[Any]:
    return [
        SimpleNamespace(**{str(k): v for k, v in row.items()}) for row in frame.to_dict("records")
    ]


ANOVA_HEADER = (
    "Item",
    "n",
    "F",
    "p",
    "η²p",
    "η²G",
    "Mauchly W",
    "p (W)",
    "ε GG",
    "p GG",
    "Friedman χ²(3)",
    "p",
    "Kendall W",
)


def _anova_row(r: Any) -> list[str]:
    return [
        _label(r.item),
        str(r.n),
        f"F({r.df1:g}, {r.df2:g}) = {r.F:.2f}",
        _p(r.p),
        _number(r.np2, 3),
        _number(r.ges, 3),
        _number(r.mauchly_W, 3),
        _p(r.mauchly_p),
        _number(r.eps_gg, 3),
        _p(r.p_gg),
        f"{r.friedman_chi2:.2f}",
        _p(r.friedman_p),
        _number(r.kendall_W, 3),
    ]


def _anova_section(anova: pd.DataFrame) -> str:
    rows = [_anova_row(r) for r in _records(anova[anova["source"] == "condition"])]
    factorial = [
        [
            _label(r.item),
            str(r.source),
            f"F(1, {r.df2:g}) = {r.F:.2f}",
            _p(r.p),
            _number(r.np2, 3),
            _number(r.ges, 3),
        ]
        for r in _records(anova[anova["source"] != "condition"])
    ]
    return (
        "<h2>Repeated-measures ANOVA and Friedman test per item</h2>\n"
        + _table(list(ANOVA_HEADER), rows)
        + "<h2>Supplement: 2 (role) × 2 (expression) ANOVA</h2>\n"
        + _table(["Item", "Effect", "F", "p", "η²p", "η²G"], factorial, text_columns=2)
    )


def _posthoc_section(posthoc: pd.DataFrame, chosen: str) -> str:
    methods = [*POSTHOC_METHODS, "wilcoxon-holm"]
    wide = posthoc.pivot_table(
        index=["item", "a", "b"], columns="method", values="p_adj", sort=False
    ).reset_index()
    diffs = posthoc[posthoc["method"] == chosen].set_index(["item", "a", "b"])["diff"]
    rows = [
        [
            _label(str(r["item"])),
            f"{r['a']}-{r['b']}",
            f"{diffs[(r['item'], r['a'], r['b'])]:+.2f}",
            *(_p(r[m]) for m in methods),
        ]
        for _, r in wide.iterrows()
    ]
    header = [
        "Item",
        "Pair",
        "diff (a − b)",
        *(f"p {m}" + (" ★" if m == chosen else "") for m in methods),
    ]
    return (
        "<h2>Post-hoc comparisons: adjusted p by every method</h2>\n"
        '<p class="note">★ marks the method of Table 1. Full statistics (SE, t or V, df, '
        "unadjusted p) are in <code>posthoc.csv</code>.</p>\n"
        + _table(header, rows, text_columns=2)
    )


def _effects_section(study: StudyAnalysis) -> str:
    header = ["Item", "n", *(f"{a}-{b}" for a, b in PAIRS)]
    rows = [
        [_label(item), str(result.n)]
        + [effect_text(row).removeprefix("d_z = ") for _, row in result.effects.iterrows()]
        for item, result in study.items.items()
    ]
    return (
        "<h2>Effect sizes: Cohen's d_z per pair</h2>\n"
        '<p class="note">d_z of a − b over the complete participants, [95% interval from the '
        "noncentral t]; also in <code>effects.csv</code>. Generalized η² (η²G, as afex) is in "
        "the ANOVA table above.</p>\n" + _table(header, rows, text_columns=2)
    )


MIXED_METHOD = (
    "<p>Each item was also modelled with participants <em>and</em> riddles as crossed random "
    "effects, on every answer given (a participant who skipped a condition stays in): a linear "
    "mixed model <code>rating ~ condition + (1 | participant) + (1 | riddle)</code> fitted by "
    "REML, with Satterthwaite's degrees of freedom (as <code>lme4::lmer</code> with "
    "<code>lmerTest</code>), and a cumulative link mixed model <code>ordered(rating) ~ "
    "condition + (1 | participant) + (1 | riddle)</code> (logit link, flexible thresholds, "
    "Laplace approximation, as <code>ordinal::clmm</code>), which treats the ratings as "
    "ordinal. SS is the reference condition; the CLMM's estimates are on the latent logit "
    "scale (positive = higher ratings) and its variances are those of the random effects. "
    "Each model's six pairwise contrasts are Holm-adjusted. A fit whose variance of a random "
    'effect is at 0 is <span class="singular">singular</span>: the data do not show that '
    "variance, and the model equals one without it.</p>\n"
)


def _agreement(study: StudyAnalysis) -> str:
    found = disagreements(study.table1, study.mixed)
    cells = len(study.table1.pairs) * sum(item in study.mixed for item in study.table1.columns)
    parts = []
    for model, label in MODEL_LABELS.items():
        count = sum(d.model == model for d in found)
        parts.append(
            f"the {label} agrees with all {cells}"
            if count == 0
            else f"the {label} disagrees in {count} of {cells}"
        )
    sentence = (
        f"<p><strong>Against Table 1's stars ({html.escape(study.posthoc_method)}):</strong> "
        f"{parts[0]} cells, {parts[1]} (same significance at .05 and same higher condition).</p>\n"
    )
    if not found:
        return sentence
    items = "".join(
        f"<li>{html.escape(_label(d.item))}, {d.pair}: Table 1 {html.escape(d.table1)}, "
        f"{MODEL_LABELS[d.model]} {html.escape(d.mixed)}</li>"
        for d in found
    )
    return sentence + f'<ul class="note">{items}</ul>\n'


def _fit_note(models: MixedModels) -> str:
    lmm, clmm = models.lmm, models.clmm
    notes = []
    for label, fit, loglik in (("LMM", lmm, lmm.reml_loglik), ("CLMM", clmm, clmm.loglik)):
        v = fit.variances
        parts = [f"participant {v.participant:.3f}", f"riddle {v.riddle:.3f}"]
        if v.residual is not None:
            parts.append(f"residual {v.residual:.3f}")
        kind = "REML log-likelihood" if label == "LMM" else "log-likelihood"
        text = html.escape(f"{label} variances: {', '.join(parts)}; {kind} {loglik:.2f}")
        if fit.at_zero:
            text += (
                '; <span class="singular">singular fit</span> '
                f"({html.escape(' and '.join(fit.at_zero))} variance at 0)"
            )
        notes.append(text)
    if clmm.hessian == "exact":
        notes.append(
            "CLMM standard errors from the exact Hessian: clmm's finite-difference one is not "
            "positive definite here (R reports no standard errors)"
        )
    elif clmm.hessian == "none":
        notes.append(
            "no CLMM standard errors: the Hessian is not positive definite (estimates that "
            "run off to large values mean ratings the conditions separate perfectly)"
        )
    rows = f"{lmm.n_obs} answers, {lmm.n_participants} participants, {lmm.n_riddles} riddles"
    return f'<p class="note">{rows}. ' + ". ".join(notes) + ".</p>\n"


def _mixed_item(item: str, models: MixedModels) -> str:
    lmm = models.lmm.fixed.set_index("term")
    clmm = models.clmm.fixed.set_index("term")
    rows = []
    for term in lmm.index:
        left = lmm.loc[term]
        right = (
            [
                f"{clmm.loc[term, 'estimate']:+.3f}",
                f"{clmm.loc[term, 'se']:.3f}",
                f"{clmm.loc[term, 'z']:.2f}",
                _p(clmm.loc[term, "p"]),
            ]
            if term in clmm.index
            else ["", "", "", ""]
        )
        rows.append(
            [
                str(term),
                f"{left['estimate']:+.3f}",
                f"{left['se']:.3f}",
                f"{left['df']:.1f}",
                f"{left['t']:.2f}",
                _p(left["p"]),
                *right,
            ]
        )
    thresholds = ", ".join(
        f"{row['threshold']}: {row['estimate']:.2f}" for _, row in models.clmm.thresholds.iterrows()
    )
    header = ["Term", "LMM estimate", "SE", "df", "t", "p", "CLMM estimate", "SE", "z", "p"]
    return (
        f"<h3>{html.escape(_label(item))}</h3>\n"
        + _table(header, rows)
        + f'<p class="note">CLMM thresholds {html.escape(thresholds)}.</p>\n'
        + _fit_note(models)
    )


def _mixed_pairs(study: StudyAnalysis) -> str:
    rows = []
    for item, models in study.mixed.items():
        chosen = study.items[item].posthoc[study.posthoc_method]
        for (_, p_row), (_, l_row), (_, c_row) in zip(
            chosen.iterrows(),
            models.lmm.contrasts.iterrows(),
            models.clmm.contrasts.iterrows(),
            strict=True,
        ):
            rows.append(
                [
                    _label(item),
                    f"{p_row['a']}-{p_row['b']}",
                    cell_text(p_row),
                    f"{l_row['estimate']:+.2f}",
                    _p(l_row["p_adj"]),
                    cell_text(l_row),
                    f"{c_row['estimate']:+.2f}",
                    _p(c_row["p_adj"]),
                    cell_text(c_row),
                ]
            )
    header = [
        "Item",
        "Pair",
        f"{study.posthoc_method}",
        "LMM a − b",
        "p (Holm)",
        "LMM",
        "CLMM a − b",
        "p (Holm)",
        "CLMM",
    ]
    return "<h3>Pairs by the three analyses</h3>\n" + _table(header, rows, text_columns=3)


def _mixed_section(study: StudyAnalysis) -> str:
    if not study.mixed:
        return ""
    parts = [
        "<h2>Mixed models: participants and riddles as random effects</h2>\n",
        MIXED_METHOD,
        _agreement(study),
        _mixed_pairs(study),
    ]
    parts += [_mixed_item(item, models) for item, models in study.mixed.items()]
    return "".join(parts)


def _exclusions_section(study: StudyAnalysis) -> str:
    exclusions = study.exclusions
    heading = "<h2>Exclusions</h2>\n"
    if not exclusions:
        return heading + "<p>No participant was left out of any item.</p>\n"
    rows = [[_label(e.item), e.participant, e.reason] for e in exclusions]
    return (
        heading + f"<p>{len(exclusions)} participant–item exclusion(s): each participant below was "
        "left out of that item's analysis only.</p>\n"
        + _table(["Item", "Participant", "Reason"], rows, text_columns=3)
    )


def _figures(figures: Mapping[str, bytes]) -> str:
    parts = ["<h2>Plots</h2>\n"]
    for name, data in figures.items():
        encoded = base64.b64encode(data).decode("ascii")
        parts.append(
            f'<p><img alt="{html.escape(name)}" src="data:image/png;base64,{encoded}"></p>\n'
        )
    return "".join(parts)


def render_html(
    study: StudyAnalysis,
    anova: pd.DataFrame,
    posthoc: pd.DataFrame,
    figures: Mapping[str, bytes],
    *,
    source: str = "",
) -> str:
    """The whole report as one HTML document, images embedded (no external files)."""
    counts = ", ".join(f"{_label(i)} {r.n}" for i, r in study.items.items())
    origin = f" from <code>{html.escape(source)}</code>" if source else ""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>Riddle study: analysis</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        "<h1>Riddle study: analysis report</h1>\n"
        f"<p>{len(study.participants)} participants{origin}. Complete cases per item: "
        f"{html.escape(counts)}.</p>\n"
        "<h2>Method</h2>\n"
        + method_statement(study)
        + "<h2>Table 1</h2>\n"
        + to_html(study.table1)
        + _disagreements(study)
        + _anova_section(anova)
        + _posthoc_section(posthoc, study.posthoc_method)
        + _effects_section(study)
        + _mixed_section(study)
        + _figures(figures)
        + _exclusions_section(study)
        + '<p class="note">Generated by <code>laughlab analyze</code>.</p>\n</body>\n</html>\n'
    )
