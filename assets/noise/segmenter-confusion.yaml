# The error structure of a LiDAR semantic segmenter, for `ogmsim calibrate-noise --confusion`
# (docs/GRID.md "Segmentation noise"; docs/RESULTS.md "SMGM quality"). Rows are the true
# SMGM id 0..11, columns the reported id; calibrate-noise scales the off-diagonal part
# ((1 - s) I + s C) to a target per-point mIoU. Where a point is wrong, it is wrong the way
# segmenters on SemanticKITTI are: within a family of look-alike classes (vehicle types
# with each other, a person on or off a bicycle, road with the undrivable surfaces beside
# it, the vertical structure classes with each other), with a share to "others". Ground
# points are confused with ground only: a ground point reported as a structure class would
# be promoted by the SMGM priority rule (docs/GRID.md) to a whole cell. Two ids
# are never produced by the segmenter: 0 (a cell without points) and 10, ego, which the
# reference pipeline assigns geometrically to points inside the ego's box; their rows are
# the identity and no row reports them. Uniform flips to every id (the default without
# this file) turn a few percent of road points into pedestrians and ego points, which the
# SMGM's priority rule then promotes to whole cells.
smgm:
  noise:
    enabled: true
    confusion:
      #    0    1    2    3    4    5    6    7    8    9   10   11
      - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  #  0 unobserved
      - [0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2]  #  1 car
      - [0.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2]  #  2 other vehicle
      - [0.0, 0.0, 0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2]  #  3 bicyclist
      - [0.0, 0.0, 0.0, 0.6, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2]  #  4 pedestrian
      - [0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.3, 0.3, 0.0, 0.0, 0.0, 0.3]  #  5 traffic object
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.4, 0.0, 0.0, 0.0, 0.4]  #  6 building
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, 0.3, 0.0, 0.3]  #  7 vegetation
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]  #  8 road
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]  #  9 undrivable
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]  # 10 ego
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.4, 0.3, 0.0, 0.3, 0.0, 0.0]  # 11 others
