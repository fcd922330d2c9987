"""The L32 orthogonal study at the paper's geometry, compared with PFC2D."""
