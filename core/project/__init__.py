"""The orientation project: the document beside the scan, and its orientation (fiducials → IO,
GCPs → resection → the sensor model the RPC engine fits)."""
