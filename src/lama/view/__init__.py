"""Views: the cell, the plan and the run as one self-contained HTML page, and
plots of forces and contact histories (thesis figs. 1.6, 4.20, 5.11, 5.13)."""
