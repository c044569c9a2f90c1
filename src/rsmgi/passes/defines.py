"""Numbers that Python and the shaders share. They reach GLSL only as #defines from here
(tests/test_stages.py test10 checks that no shader types a work-group size or binding itself)."""

from ..lights import MAX_VIEWS
from ..scene.material import DIELECTRIC_F0, LAMBERT_ROUGHNESS, ROUGHNESS_MIN, VPL_ROUGHNESS_MIN

VPL_BINDING = 0  # storage buffer: the VPLs
ISM_OBJECT_POINTS_BINDING = 1  # storage buffer: ISM points in object space
ISM_WORLD_POINTS_BINDING = 2  # storage buffer: ISM points in world space
VPL_STATS_BINDING = 3  # storage buffer: one vec4 of statistics over the VPLs (vpl.glsl)
# storage buffer: the ISMs' exact triangles, world space (shares VPL_STATS_BINDING's
# point: the ISM build reads no statistics, and every pass binds its buffers before it runs)
ISM_WORLD_TRIANGLES_BINDING = 3
# the same triangles where the ISM lookups ray cast them (ism_lookup.glsl); the gathers
# read VPL_STATS_BINDING, but no points: the point passes bind their own buffers
ISM_LOOKUP_TRIANGLES_BINDING = ISM_OBJECT_POINTS_BINDING
# vec4s of an exact triangle in world space: its vertices (the first's w: its quad
# partner's index, or −1) and its plane (N, N·p0) (ism_triangles.glsl)
ISM_TRIANGLE_VEC4S = 4
# storage buffer: every mesh's transform, for the dispatch that moves the ISMs' points or
# triangles (shares REBUILD_MESHES_BINDING's point: that dispatch binds its own buffers)
ISM_POSES_BINDING = 4
REBUILD_MESHES_BINDING = 4  # storage buffers of the visibility buffer's rebuild: meshes,
REBUILD_VERTICES_BINDING = 5  # every mesh's vertices and
REBUILD_INDICES_BINDING = 6  # indices, packed (passes/visibility.py)
PAD_BINDING = 7  # storage buffer: the benchmark's GPU pad
BOUNCE_NEXT_BINDING = 4  # further bounces (bounce.glsl): the new VPL buffer,
BOUNCE_CANDIDATES_BINDING = 5  # the candidates' flux and running sum,
BOUNCE_ALBEDO_BINDING = 6  # each mesh's albedo (sharing the rebuild's binding points)
BOUNCE_KERNELS = {"BOUNCE_CANDIDATES": 1, "BOUNCE_SCAN": 2, "BOUNCE_EMIT": 3}
BOUNCE_SCAN_GROUP = 1024  # the running sum's one work group
BOUNCE_GATHER_GROUP = 64  # threads that gather one candidate's irradiance together
# The compute rasterizer's storage buffers (raster.glsl). They share binding points with
# the VPL and ISM buffers above: every pass binds its buffers right before it runs.
RASTER_TARGET_BINDING = 0  # per pixel: id, depth bits
RASTER_TRIS_BINDING = 1  # large triangles' edge functions
RASTER_LARGE_BINDING = 2  # large triangles' boxes
RASTER_PAIRS_BINDING = 3  # (large triangle, tile) pairs
RASTER_COUNTERS_BINDING = 7  # counts and indirect dispatch sizes
BACK_FACE_BIT = 1 << 31  # visibility buffer ids: the pixel sees the triangle's back
VERTEX_FLOATS = 8  # a mesh vertex on the GPU: position 3, normal 3, uv 2 (geometry.py)
VPL_STRIDE_VEC4 = 4  # vec4s per VPL in the buffer; vpl.glsl checks its struct against it
VPL_LOCAL_SIZE = 64
# A VPL's clamp radius², per A/π of the surface area A it stands for (vpl.glsl): twice
# the disc's radius, so that the clamped kernel is smooth over the VPLs' spacing.
VPL_DISC_SCALE = 4.0
# ISM point discs, in point spacings: all of them, and the widened ones that far points
# test texel centres with (ism_splat_common.glsl).
ISM_POINT_RADIUS = 0.75
ISM_COVER_RADIUS = 1.2
IMAGE_GROUP = 16  # work groups of IMAGE_GROUP² threads for per-pixel passes
PYRAMID_GROUP = 8  # work groups of 8² for the luminance pyramid and the ISM pull-push
# Levels of the luminance pyramid that one dispatch writes (lum_pyramid.glsl): a thread's
# 2x2 texels, then the group's PYRAMID_GROUP² sums halved down to one.
PYRAMID_LEVELS = PYRAMID_GROUP.bit_length() + 1
POINT_GROUP = 256  # work groups for per-point passes (ISM points, GPU pad)
ISM_BUILD_GROUP = 256  # threads of the work group that builds one VPL's map (ism_build.glsl)
ISM_BUILD_UNROLL = 4  # points a build thread reads before it splats them (ism_build.glsl)
# Largest ISM map built in shared memory: its level 0 and pyramid, (4/3)·64²·4 bytes,
# and the queue of near splats (8 bytes each) fit the 32 KiB that every GL 4.3 gives a
# work group.
ISM_BUILD_MAX_SIZE = 64
# Near splats (several texels each) that the build queues per VPL to splat them together
# after the far ones (ism_build.glsl); more than this are splatted where they were found.
ISM_NEAR_QUEUE = 1024
# Exact triangles a build work group sets up at a time (one a thread), then draws the
# texels of together (ism_build.glsl): their ISM_TRI_FLOATS floats each (a triangle's
# cone: three edge planes and its own) fit the near queue's memory.
# 256 (one a thread) was slower at 32² maps too (docs/benchmarks.md, twenty-first session).
ISM_TRIANGLE_CHUNK = 128
ISM_TRI_FLOATS = 12
# A build thread ray casts up to this many texels of a row of an exact triangle's texel
# box, those within the triangle's span on the row (ism_build.glsl's row_span).
ISM_SEGMENT = 16
assert ISM_TRIANGLE_CHUNK * ISM_TRI_FLOATS <= 2 * ISM_NEAR_QUEUE
# With exact triangles, the pull-push fills holes between points from blocks of at most
# this many texels a side (ism_build.glsl).
ISM_HYBRID_BLOCK = 4
# ism_build.glsl packs a triangle's texel box into 6-bit corners and 7-bit sides, its
# first item into 20 bits and the chunk's count into 11 (s_tris): maps up to 64², and a
# chunk no larger than the group that sets it up.
assert ISM_BUILD_MAX_SIZE <= 64 and ISM_TRIANGLE_CHUNK <= ISM_BUILD_GROUP
# A map's place in the ISM atlas as one float, tx + ISM_TILE_CODE·ty (ism_lookup.glsl):
# exact while both are below it, i.e. for any VPL count up to MAX_VPLS.
ISM_TILE_CODE = 4096
# The compute rasterizer (raster.glsl): its kernels and atomic schemes, tiles of
# RASTER_TILE² pixels (a work group each), and the bounding-box area in pixels up to which
# one thread rasterizes a triangle alone.
RASTER_KERNELS = {"RASTER_CLEAR": 0, "RASTER_SETUP": 1, "RASTER_ARGS": 2, "RASTER_EXPAND": 3,
                  "RASTER_TILES": 4}  # fmt: skip
RASTER_MODES = {"RASTER_MODE_64": 0, "RASTER_MODE_DEPTH": 1, "RASTER_MODE_ID": 2}
RASTER_COUNTERS = 10  # raster.glsl's counters: two dispatches, two counts, two done counts
RASTER_TILE = 16
RASTER_SMALL_AREA = 64
RASTER_SETUP_GROUP = 64
RASTER_EXPAND_GROUP = 256
# A draw of at most this many SETUP groups has its last group write the next dispatches
# (raster.glsl); a larger one takes the ARGS dispatches, which cost it less than every
# group's done count (docs/benchmarks.md, eighteenth session).
RASTER_LAST_WRITES_GROUPS = 1024
RASTER_MAX_VIEWS = 16  # views one compute-raster draw takes (the RSM's tiles at once)
MAX_GROUPS_X = 65535  # work groups along x (and y, z) that every GL 4.3 dispatches
FILTER_LONG, FILTER_SHORT = 64, 4  # the interleave filter's strips: 64×4, then 4×64
OUT_IMAGE = 0  # image units: a pass's first, second and third output
OUT_IMAGE_2 = 1
OUT_IMAGE_3 = 2
OUT_IMAGE_4 = 3
OUT_IMAGE_5 = 4
ALBEDO_UNIT = 0  # texture unit of a mesh's base colour texture (G-buffer and RSM draws)
LOBE_UNIT = 1  # and of its metallic-roughness texture
PRESENT_RADIANCE = 0
PRESENT_COLOR = 1
PRESENT_NORMAL = 2
PRESENT_GRAY = 3

DEFINES: dict[str, int | float | str] = {
    "VPL_BINDING": VPL_BINDING,
    "ISM_OBJECT_POINTS_BINDING": ISM_OBJECT_POINTS_BINDING,
    "ISM_WORLD_POINTS_BINDING": ISM_WORLD_POINTS_BINDING,
    "VPL_STATS_BINDING": VPL_STATS_BINDING,
    "ISM_WORLD_TRIANGLES_BINDING": ISM_WORLD_TRIANGLES_BINDING,
    "ISM_LOOKUP_TRIANGLES_BINDING": ISM_LOOKUP_TRIANGLES_BINDING,
    "ISM_TRIANGLE_VEC4S": ISM_TRIANGLE_VEC4S,
    "ISM_POSES_BINDING": ISM_POSES_BINDING,
    "PAD_BINDING": PAD_BINDING,
    "REBUILD_MESHES_BINDING": REBUILD_MESHES_BINDING,
    "REBUILD_VERTICES_BINDING": REBUILD_VERTICES_BINDING,
    "REBUILD_INDICES_BINDING": REBUILD_INDICES_BINDING,
    "BOUNCE_NEXT_BINDING": BOUNCE_NEXT_BINDING,
    "BOUNCE_CANDIDATES_BINDING": BOUNCE_CANDIDATES_BINDING,
    "BOUNCE_ALBEDO_BINDING": BOUNCE_ALBEDO_BINDING,
    **BOUNCE_KERNELS,
    "BOUNCE_SCAN_GROUP": BOUNCE_SCAN_GROUP,
    "BOUNCE_GATHER_GROUP": BOUNCE_GATHER_GROUP,
    "RASTER_TARGET_BINDING": RASTER_TARGET_BINDING,
    "RASTER_TRIS_BINDING": RASTER_TRIS_BINDING,
    "RASTER_LARGE_BINDING": RASTER_LARGE_BINDING,
    "RASTER_PAIRS_BINDING": RASTER_PAIRS_BINDING,
    "RASTER_COUNTERS_BINDING": RASTER_COUNTERS_BINDING,
    **RASTER_KERNELS,
    **RASTER_MODES,
    "RASTER_COUNTERS": RASTER_COUNTERS,
    "RASTER_TILE": RASTER_TILE,
    "RASTER_SMALL_AREA": RASTER_SMALL_AREA,
    "RASTER_SETUP_GROUP": RASTER_SETUP_GROUP,
    "RASTER_EXPAND_GROUP": RASTER_EXPAND_GROUP,
    "RASTER_MAX_VIEWS": RASTER_MAX_VIEWS,
    "MAX_GROUPS_X": f"{MAX_GROUPS_X}u",
    "COMPUTE_RASTER": 0,  # 1: the G-buffer rebuild reads the compute rasterizer's target
    "BACK_FACE_BIT": f"{BACK_FACE_BIT:#x}u",
    "VERTEX_FLOATS": VERTEX_FLOATS,
    "VPL_STRIDE_VEC4": VPL_STRIDE_VEC4,
    "VPL_LOCAL_SIZE": VPL_LOCAL_SIZE,
    "VPL_DISC_SCALE": VPL_DISC_SCALE,
    "ISM_POINT_RADIUS": ISM_POINT_RADIUS,
    "ISM_COVER_RADIUS": ISM_COVER_RADIUS,
    "IMAGE_GROUP": IMAGE_GROUP,
    "PYRAMID_GROUP": PYRAMID_GROUP,
    "PYRAMID_LEVELS": PYRAMID_LEVELS,
    "POINT_GROUP": POINT_GROUP,
    "ISM_BUILD_GROUP": ISM_BUILD_GROUP,
    "ISM_BUILD_UNROLL": ISM_BUILD_UNROLL,
    "ISM_NEAR_QUEUE": ISM_NEAR_QUEUE,
    "ISM_SEGMENT": ISM_SEGMENT,
    "ISM_TRIANGLE_CHUNK": ISM_TRIANGLE_CHUNK,
    "ISM_TRI_FLOATS": ISM_TRI_FLOATS,
    "ISM_HYBRID_BLOCK": ISM_HYBRID_BLOCK,
    "ISM_TILE_CODE": ISM_TILE_CODE,
    "FILTER_LONG": FILTER_LONG,
    "FILTER_SHORT": FILTER_SHORT,
    "OUT_IMAGE": OUT_IMAGE,
    "OUT_IMAGE_2": OUT_IMAGE_2,
    "OUT_IMAGE_3": OUT_IMAGE_3,
    "OUT_IMAGE_4": OUT_IMAGE_4,
    "OUT_IMAGE_5": OUT_IMAGE_5,
    "DIELECTRIC_F0": DIELECTRIC_F0,
    "ROUGHNESS_MIN": ROUGHNESS_MIN,
    "VPL_ROUGHNESS_MIN": VPL_ROUGHNESS_MIN,
    "LAMBERT_ROUGHNESS": LAMBERT_ROUGHNESS,
    "GLOSSY": 0,  # 1: glTF materials are shaded glossy (--glossy; passes/glossy.py)
    "LIGHT_VIEWS": MAX_VIEWS,
    "PRESENT_RADIANCE": PRESENT_RADIANCE,
    "PRESENT_COLOR": PRESENT_COLOR,
    "PRESENT_NORMAL": PRESENT_NORMAL,
    "PRESENT_GRAY": PRESENT_GRAY,
    "ISM": 0,  # 1 in the indirect programs that read the imperfect shadow maps
    "ISM_CAST": 0,  # 1 where they and the ISM build cast exact texels (--ism-exact cast)
    "ADD": 0,  # 1: the interleave filter adds a second image after filtering
    "COMPACT": 0,  # 1: the gather and filter read the compact G-buffer (passes/compact.py),
    "COMPACT_K": 1,  # de-interleaved for K
}
