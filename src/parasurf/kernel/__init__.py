"""The kernel adapter: with :mod:`parasurf.brep` (which constructs), the only package that imports OCP.

guard (kernel() context, done(), checked()), topo (explorer, unwrapping, bounding boxes),
forked (kernel work in children of a helper process, so that the caller never forks), validity
convert (gp and TColgp values, knot vectors, transforms), props (accurate area, volume,
centroid), evaluate and project (bulk face evaluation and foot points), prepare (shapes made
ready for a file), exchange (XCAF documents, STEP text), mesh (meshing, STL and glTF writers).
"""
