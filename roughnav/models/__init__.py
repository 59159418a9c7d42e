"""Learned predictors that are not agents: :mod:`roughnav.models.terrain`, the hindsight
paper's action-conditioned terrain model (Manderson et al., after Kahn et al.'s generalized
computation graphs)."""
