"""The flat-joint model's L32 study and its ANOVA."""
