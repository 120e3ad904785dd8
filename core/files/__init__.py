"""Files: strict reading of user text files, temporary files and atomic writes, GDAL errors,
output-path identity checks, and a scan's own georeference."""
