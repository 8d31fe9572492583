"""Closed-form models of specific mechanisms, kept apart from the generic URDF path so that
the two can be compared in tests."""
from .pm_2pus_2prs import Pm2PUS2PRS

__all__ = ["Pm2PUS2PRS"]
