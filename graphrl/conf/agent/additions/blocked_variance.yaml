# The target of a move blocked at once counts as a known state for var_σ (docs/additions.md).
blocked_variance: {}
