"""Analysis: trims, closed-loop linearisation and eigenvalues, metrics, claims, Lyapunov checks."""

__all__: list[str] = []
