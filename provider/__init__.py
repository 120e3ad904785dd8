"""Processing provider `rpcortho`: one algorithm per module."""
