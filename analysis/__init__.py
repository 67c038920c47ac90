"""Study data analysis: repeated-measures ANOVA, post-hoc tests, Table 1, plots, report."""
