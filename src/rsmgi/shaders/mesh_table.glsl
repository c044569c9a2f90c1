// The frame's meshes for passes that look triangles up by number (the visibility buffer's
// rebuild, the compute rasterizer): a table of per-mesh records and every mesh's vertices
// and indices packed into one buffer each (passes/geometry.py SceneGeometry.packed,
// passes/visibility.py writes the records).

// Flags of MeshRecord.bases.w.
const uint MESH_TWO_SIDED = 1u;
const uint MESH_MIRRORED = 2u;  // the transform's determinant is negative: windings flip

struct MeshRecord {
    uvec4 bases;        // first triangle (frame numbering), first vertex, first index, flags
    vec4 albedo;        // base colour factor (linear), w = the texture's layer (compute raster)
    vec4 lobe;          // roughness (< 0: Lambertian), metallic (scene/material.py) factors,
                        // z = the metallic-roughness texture's layer (0: none)
    mat4 model;
    mat4 normal_matrix; // mat3 in the upper left
};
layout(std430, binding = REBUILD_MESHES_BINDING) readonly buffer Meshes { MeshRecord meshes[]; };
layout(std430, binding = REBUILD_VERTICES_BINDING) readonly buffer Vertices { float vertices[]; };
layout(std430, binding = REBUILD_INDICES_BINDING) readonly buffer Indices { uint indices[]; };
uniform int u_meshes;

vec3 vertex_vec3(uint v, int offset) {
    int i = int(v) * VERTEX_FLOATS + offset;
    return vec3(vertices[i], vertices[i + 1], vertices[i + 2]);
}

vec2 vertex_uv(uint v) {
    int i = int(v) * VERTEX_FLOATS + 6;
    return vec2(vertices[i], vertices[i + 1]);
}

// The mesh whose triangle range holds `tri` (meshes are sorted by triangle base).
int mesh_of(uint tri) {
    int lo = 0, hi = u_meshes - 1;
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (meshes[mid].bases.x <= tri) lo = mid; else hi = mid - 1;
    }
    return lo;
}

// Triangle `tri`'s vertex numbers in the packed vertex buffer.
uvec3 triangle_vertices(MeshRecord m, uint tri) {
    uint first = m.bases.z + 3u * (tri - m.bases.x);
    return m.bases.y + uvec3(indices[first], indices[first + 1u], indices[first + 2u]);
}
