/* fuzz_obj.c - libFuzzer harness for the Wavefront OBJ reader
 * (uvt_mesh_parse_obj and uvt_mesh_parse_obj_refs, uvtrace/obj.h) and the
 * MTL reader (uvt_mtl_parse): every input is read as all three.
 *
 * The input is the text of an OBJ file. On success every face must satisfy
 * what obj.h promises (n = 3 or 4, indices in range, vt/vn all or none,
 * finite values), checked here so that a parser that "succeeds" with a bad
 * mesh is a crash, not a silent pass. Replayed without libFuzzer by
 * tests/test_regress.c over tests/regress/obj/.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "uvtrace.h"
#include "uvtrace/obj.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_mesh(const uvt_mesh *m)
{
    size_t i;
    int c;
    for (i = 0; i < m->n_positions; i++)
        if (!isfinite(m->positions[i].x) || !isfinite(m->positions[i].y) ||
            !isfinite(m->positions[i].z))
            abort();
    for (i = 0; i < m->n_uvs; i++)
        if (!isfinite(m->uvs[i].x) || !isfinite(m->uvs[i].y)) abort();
    for (i = 0; i < m->n_normals; i++)
        if (!isfinite(m->normals[i].x) || !isfinite(m->normals[i].y) ||
            !isfinite(m->normals[i].z))
            abort();
    for (i = 0; i < m->n_faces; i++) {
        const uvt_face *f = &m->faces[i];
        if (f->n != 3 && f->n != 4) abort();
        for (c = 0; c < f->n; c++) {
            if (f->v[c] < 0 || (size_t)f->v[c] >= m->n_positions) abort();
            if ((f->vt[0] < 0) != (f->vt[c] < 0)) abort();
            if ((f->vn[0] < 0) != (f->vn[c] < 0)) abort();
            if (f->vt[c] >= 0 && (size_t)f->vt[c] >= m->n_uvs) abort();
            if (f->vn[c] >= 0 && (size_t)f->vn[c] >= m->n_normals) abort();
        }
    }
}

/* On success every MTL entry has a name and non-negative, finite numbers. */
static void check_mtl(const uvt_mtl *m)
{
    size_t i;
    for (i = 0; i < m->n; i++) {
        const uvt_mtl_material *e = &m->items[i];
        if (!e->name[0] || memchr(e->name, '\0', sizeof e->name) == NULL) abort();
        if (!(e->kd.x >= 0 && e->kd.y >= 0 && e->kd.z >= 0 && e->ks.x >= 0 && e->ks.y >= 0 &&
              e->ks.z >= 0 && e->ns > 0) ||
            !isfinite(e->kd.x) || !isfinite(e->ks.x) || !isfinite(e->ns))
            abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uvt_mesh mesh;
    uvt_diag diag;
    uvt_status st;
    uvt_obj_refs refs;
    uvt_mtl mtl;

    memset(&diag, 0, sizeof diag);
    st = uvt_mtl_parse((const char *)data, size, "fuzz.mtl", "dir", &mtl, &diag);
    if (st == UVT_OK) check_mtl(&mtl);
    else if (mtl.n || mtl.items || memchr(diag.message, '\0', sizeof diag.message) == NULL) abort();
    uvt_mtl_free(&mtl);

    st = uvt_mesh_parse_obj_refs((const char *)data, size, "fuzz.obj", &mesh, &refs, &diag);
    if (st == UVT_OK) {
        size_t i;
        check_mesh(&mesh);
        for (i = 0; i < mesh.n_faces; i++)
            if (!mesh.face_materials || mesh.face_materials[i] < -1 ||
                (mesh.face_materials[i] >= 0 && (size_t)mesh.face_materials[i] >= refs.n_materials))
                abort();
    } else if (mesh.n_faces || mesh.faces || refs.n_materials || refs.materials) {
        abort();
    }
    uvt_mesh_free(&mesh);
    uvt_obj_refs_free(&refs);

    memset(&diag, 0, sizeof diag);
    st = uvt_mesh_parse_obj((const char *)data, size, "fuzz.obj", &mesh, &diag);
    if (st == UVT_OK) {
        check_mesh(&mesh);
    } else if (mesh.n_positions || mesh.n_faces || mesh.positions || mesh.faces ||
               memchr(diag.message, '\0', sizeof diag.message) == NULL) {
        abort(); /* on failure the mesh is empty and the message a C string */
    }
    uvt_mesh_free(&mesh);
    return 0;
}
