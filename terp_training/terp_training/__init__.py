"""TERP training side: simulation, networks, training, export and evaluation.

The C++ cores are reached through one binding module, ``terp_training.core``.
"""

__version__ = "0.1.0"
