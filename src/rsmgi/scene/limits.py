"""What float32 and the GPU can carry, for scene values.

Coordinates up to 1e6 m keep squared distances (1e12) and their products far inside
float32's range (3.4e38); light values up to 1e15 W/sr or W/m², times the exposure and
artist scales (at most 1e6 each, see settings.py), stay finite too.
"""

MAX_COORDINATE = 1e6  # metres, in world space
MIN_SCENE_RADIUS = 1e-4  # metres: a smaller scene has no usable depth range
MAX_LIGHT_VALUE = 1e15  # W/sr (intensity) or W/m² (irradiance), per channel
# A transform whose smallest singular value is below this fraction of its largest one
# flattens the mesh: its normals are undefined.
MIN_TRANSFORM_CONDITION = 1e-6
