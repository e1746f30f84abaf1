"""python -m models: regenerate the MJCF and URDF assets from models/bruce_data.py."""

from models.loaders import MJCF_PATH, URDF_PATH, write_assets

write_assets()
print(f"wrote {MJCF_PATH} and {URDF_PATH}")
