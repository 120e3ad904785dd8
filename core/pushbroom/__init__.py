"""The push-broom line-of-sight sensor model and its scene metadata reader."""
