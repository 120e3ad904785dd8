"""The orthophoto: planning, the warp through GDAL, ellipsoidal DEM heights, accuracy."""
