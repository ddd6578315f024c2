"""Constraints (thesis III.4, III.5): relations as values, checked on concrete
states (``evaluate``), and compiled to ranges of legal poses (``ranges``)."""
