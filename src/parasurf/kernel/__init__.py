"""The kernel adapter: the only package that imports OCP.

guard (kernel() context, done(), checked()), topo (entities and bounding boxes), convert (gp and
TColgp arrays), props (accurate area, volume, centroid), evaluate and project (bulk face
evaluation and foot points).
"""
