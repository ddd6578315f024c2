"""Tolerances of the views (lama.view), each documented.

The page's feature picking names the feature a mesh triangle lies on; these
say how close "lies on" is.
"""

#: A triangle lies on a face or a cylinder's side when its centroid is within
#: this distance of the feature's surface (metres): 10 nm, far above the
#: mesh's double-precision rounding and far below any modelled feature.
FEATURE_DISTANCE = 1e-8

#: ... and its normal is parallel to a face's normal (or perpendicular to a
#: side's axis) to within this (the cosine's distance from 1, or from 0).
FEATURE_NORMAL_COS = 1e-6
