"""Mapping: submaps (accumulate, break, grid), gridding, terrain gradient features,
Shape BoW, inpainting; side-scan waterfalls, landmarks and their association."""
