/* prepro_gmsh.c - Gmsh .msh reader, ASCII formats 2.2 and 4.1 (docs/shared
 * reference-data.md section 5).
 *
 * Volume elements: TET4 (type 4) and HEX8 (type 5); other 3-D types are refused.  Lower-
 * dimensional elements (points, lines, triangles, quadrangles) matter only through
 * their physical groups.  Physical group names (docs/notes/prepro.md):
 *   fix_C...           fix the components C (any of x, y, z), e.g. fix_xyz, fix_z
 *   disp_C=V[,C=V...]  prescribed total displacement V, e.g. disp_x=0.1
 *   force_C=V[,C=V...] nodal force V on every node of the group, e.g. force_z=-100
 * (prefixes and components case-insensitive); any other name is a plain node group.
 * Nodes are numbered by physical volume (in order of the volumes' physical tags), then
 * by file id, so each body is a contiguous node range for the control file's groups.
 * In 4.1 an element's physical groups are those of its entity ($Entities).
 * Calls: textio, error, mem, prepro_mesh. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "prepro_mesh.h"
#include "textio.h"

typedef struct {
    int dim, tag;
    char name[80];
    int line;
    int bc_kind;          /* 0 none, 1 fix, 2 disp, 3 force */
    int comp[3];          /* components named */
    double value[3];
    int key;              /* rank among physical volumes (dim 3), else 0 */
    char what[120];       /* "physical group \"NAME\"" for messages */
} phys_group;

typedef struct {
    int dim, tag, nphys, first;    /* first into ent_phys[] */
} entity;

typedef struct { int group; long node; int line; } member;

typedef struct {
    nm_text t;
    nm_rawmesh *r;
    int version;            /* 2 or 4 */
    phys_group *g;
    int ng, gcap;
    entity *ent;
    int nent, entcap;
    int *ent_phys;
    int nep, epcap;
    member *mem;
    int nmem, memcap;
    int have_entities;
} gmsh;

static int next_line(gmsh *m, const char *section, const char *expect)
{
    /* a line of separators only (",,") holds no token: it counts as blank */
    while (nm_text_getline(&m->t))
        if (!nm_is_blank(m->t.line) && nm_text_tokens(&m->t) > 0) return NM_OK;
    return nm_fail(m->t.path, m->t.lineno, "truncated file: it ends inside %s, expected %s",
                   section, expect);
}

static int expect_end(gmsh *m, const char *end)
{
    if (next_line(m, end + 4, end)) return NM_ERR;
    if (strcmp(m->t.tok[0], end) != 0)
        return nm_fail(m->t.path, m->t.lineno, "expected %s, found '%.40s'", end, m->t.line);
    return NM_OK;
}

static int tok_long(gmsh *m, int k, const char *what, long *v)
{
    if (k >= m->t.ntok)
        return nm_fail(m->t.path, m->t.lineno, "%s: expected an integer, found the end of the line", what);
    if (!nm_parse_long(m->t.tok[k], v))
        return nm_fail(m->t.path, m->t.lineno, "%s: expected an integer, found '%s'", what, m->t.tok[k]);
    return NM_OK;
}

static int tok_count(gmsh *m, int k, const char *what, long *v)
{
    if (tok_long(m, k, what, v)) return NM_ERR;
    if (*v < 0 || *v > 100000000L)
        return nm_fail(m->t.path, m->t.lineno, "%s: expected a count from 0 to 1e8, found %ld", what, *v);
    /* every counted item takes a line of at least 2 bytes: checked before allocating */
    return nm_text_check_count(&m->t, *v, 2, 0, what);
}

static phys_group *find_group(gmsh *m, int dim, int tag)
{
    int k;
    for (k = 0; k < m->ng; k++)
        if (m->g[k].dim == dim && m->g[k].tag == tag) return &m->g[k];
    return NULL;
}

/* The group (dim, tag), created unnamed if the file did not name it. */
static int group_index(gmsh *m, int dim, int tag)
{
    phys_group *p = find_group(m, dim, tag);
    if (p) return (int)(p - m->g);
    if (m->ng == m->gcap) {
        m->gcap = m->gcap ? 2 * m->gcap : 16;
        m->g = nm_realloc(m->g, (size_t)m->gcap, sizeof *m->g, "Gmsh physical groups");
    }
    p = &m->g[m->ng];
    memset(p, 0, sizeof *p);
    p->dim = dim;
    p->tag = tag;
    snprintf(p->name, sizeof p->name, "physical %s %d", dim == 3 ? "volume" : dim == 2 ?
             "surface" : dim == 1 ? "curve" : "point", tag);
    snprintf(p->what, sizeof p->what, "%s", p->name);
    return m->ng++;
}

static int starts_ci(const char *s, const char *prefix)
{
    for (; *prefix; s++, prefix++)
        if (tolower((unsigned char)*s) != *prefix) return 0;
    return 1;
}

static int comp_of(char c)
{
    c = (char)tolower((unsigned char)c);
    return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
}

/* fix_C..., disp_C=V[,C=V], force_C=V[,C=V]; other names are plain groups. */
static int parse_bc_name(gmsh *m, phys_group *p)
{
    const char *s = p->name;
    const char *form;
    if (starts_ci(s, "fix_")) {
        s += 4;
        if (!*s) goto bad_fix;
        for (; *s; s++) {
            int k = comp_of(*s);
            if (k < 0 || p->comp[k]) goto bad_fix;
            p->comp[k] = 1;
        }
        p->bc_kind = 1;
        return NM_OK;
    }
    if (starts_ci(s, "disp_")) {
        p->bc_kind = 2;
        s += 5;
        form = "disp_C=V[,C=V...]";
    } else if (starts_ci(s, "force_")) {
        p->bc_kind = 3;
        s += 6;
        form = "force_C=V[,C=V...]";
    } else {
        return NM_OK;
    }
    for (;;) {
        char num[64];
        size_t n;
        int k = comp_of(*s);
        if (k < 0 || p->comp[k] || s[1] != '=') goto bad;
        s += 2;
        n = strcspn(s, ",");
        if (n == 0 || n >= sizeof num) goto bad;
        memcpy(num, s, n);
        num[n] = '\0';
        if (!nm_parse_double(num, &p->value[k])) goto bad;
        p->comp[k] = 1;
        s += n;
        if (!*s) break;
        s++;   /* ',' */
    }
    return NM_OK;
bad:
    return nm_fail(m->t.path, p->line, "physical group \"%s\": expected %s with C one of x, y, "
                   "z and V a number", p->name, form);
bad_fix:
    return nm_fail(m->t.path, p->line, "physical group \"%s\": expected fix_ followed by "
                   "components x, y, z (e.g. fix_xyz, fix_z)", p->name);
}

static int read_physical_names(gmsh *m)
{
    long n, k;
    if (next_line(m, "$PhysicalNames", "the number of names") ||
        tok_count(m, 0, "$PhysicalNames count", &n))
        return NM_ERR;
    for (k = 0; k < n; k++) {
        const char *a, *b;
        long dim, tag;
        int gi;
        phys_group *p;
        if (next_line(m, "$PhysicalNames", "'dim tag \"name\"'") ||
            tok_long(m, 0, "physical dimension", &dim) || tok_long(m, 1, "physical tag", &tag))
            return NM_ERR;
        if (dim < 0 || dim > 3)
            return nm_fail(m->t.path, m->t.lineno, "physical dimension: expected 0 to 3, found %ld", dim);
        a = strchr(m->t.line, '"');
        b = a ? strchr(a + 1, '"') : NULL;
        if (!b || (size_t)(b - a - 1) >= sizeof p->name)
            return nm_fail(m->t.path, m->t.lineno, "physical name: expected a quoted name of at "
                           "most %d characters", (int)sizeof p->name - 1);
        if (find_group(m, (int)dim, (int)tag))
            return nm_fail(m->t.path, m->t.lineno, "physical group %ld of dimension %ld is named twice",
                           tag, dim);
        gi = group_index(m, (int)dim, (int)tag);
        p = &m->g[gi];
        memcpy(p->name, a + 1, (size_t)(b - a - 1));
        p->name[b - a - 1] = '\0';
        p->line = m->t.lineno;
        snprintf(p->what, sizeof p->what, "physical group \"%s\"", p->name);
        if (parse_bc_name(m, p)) return NM_ERR;
    }
    return expect_end(m, "$EndPhysicalNames");
}

static void add_entity(gmsh *m, int dim, int tag)
{
    entity *e;
    if (m->nent == m->entcap) {
        m->entcap = m->entcap ? 2 * m->entcap : 32;
        m->ent = nm_realloc(m->ent, (size_t)m->entcap, sizeof *m->ent, "Gmsh entities");
    }
    e = &m->ent[m->nent++];
    e->dim = dim;
    e->tag = tag;
    e->nphys = 0;
    e->first = m->nep;
}

static void add_entity_phys(gmsh *m, int phys)
{
    if (m->nep == m->epcap) {
        m->epcap = m->epcap ? 2 * m->epcap : 64;
        m->ent_phys = nm_realloc(m->ent_phys, (size_t)m->epcap, sizeof *m->ent_phys, "Gmsh entity groups");
    }
    m->ent_phys[m->nep++] = phys;
    m->ent[m->nent - 1].nphys++;
}

static int read_entities(gmsh *m)
{
    long cnt[4], k, j, tag, np, ph;
    int dim;
    if (next_line(m, "$Entities", "'numPoints numCurves numSurfaces numVolumes'")) return NM_ERR;
    for (dim = 0; dim < 4; dim++)
        if (tok_count(m, dim, "$Entities count", &cnt[dim])) return NM_ERR;
    for (dim = 0; dim < 4; dim++)
        for (k = 0; k < cnt[dim]; k++) {
            int first = dim == 0 ? 4 : 7;   /* numPhysicalTags after tag x y z / tag box */
            if (next_line(m, "$Entities", "an entity line") ||
                tok_long(m, 0, "entity tag", &tag) || tok_count(m, first, "numPhysicalTags", &np))
                return NM_ERR;
            if (first + 1 + np > m->t.ntok)
                return nm_fail(m->t.path, m->t.lineno, "entity %ld: expected %ld physical tags, "
                               "found %d values", tag, np, m->t.ntok - first - 1);
            add_entity(m, dim, (int)tag);
            for (j = 0; j < np; j++) {
                if (tok_long(m, first + 1 + (int)j, "physical tag", &ph)) return NM_ERR;
                add_entity_phys(m, group_index(m, dim, (int)(ph < 0 ? -ph : ph)));
            }
        }
    m->have_entities = 1;
    return expect_end(m, "$EndEntities");
}

static int read_nodes(gmsh *m)
{
    long n, k, b, nb, nin, dim, tag, par, id;
    long *ids = NULL;
    double x[3];
    int d;
    if (m->version == 2) {
        if (next_line(m, "$Nodes", "the number of nodes") || tok_count(m, 0, "$Nodes count", &n))
            return NM_ERR;
        for (k = 0; k < n; k++) {
            if (next_line(m, "$Nodes", "'id x y z'") || tok_long(m, 0, "node id", &id)) return NM_ERR;
            if (m->t.ntok != 4)
                return nm_fail(m->t.path, m->t.lineno, "node line: expected 'id x y z', found %d values",
                               m->t.ntok);
            for (d = 0; d < 3; d++)
                if (nm_tok_double(&m->t, 1 + d, "node coordinate", &x[d])) return NM_ERR;
            nm_rawmesh_node(m->r, id, x[0], x[1], x[2], m->t.lineno);
        }
        return expect_end(m, "$EndNodes");
    }
    if (next_line(m, "$Nodes", "'numEntityBlocks numNodes minNodeTag maxNodeTag'") ||
        tok_count(m, 0, "numEntityBlocks", &nb) || tok_count(m, 1, "numNodes", &n))
        return NM_ERR;
    for (b = 0; b < nb; b++) {
        if (next_line(m, "$Nodes", "'entityDim entityTag parametric numNodesInBlock'") ||
            tok_long(m, 0, "entityDim", &dim) || tok_long(m, 1, "entityTag", &tag) ||
            tok_long(m, 2, "parametric", &par) || tok_count(m, 3, "numNodesInBlock", &nin))
            return NM_ERR;
        if (dim < 0 || dim > 3 || (par != 0 && par != 1))
            return nm_fail(m->t.path, m->t.lineno, "node block: expected entityDim 0-3 and "
                           "parametric 0 or 1, found %ld and %ld", dim, par);
        ids = nm_realloc(ids, (size_t)(nin ? nin : 1), sizeof *ids, "Gmsh node block");
        for (k = 0; k < nin; k++) {
            if (next_line(m, "$Nodes", "a node tag") || tok_long(m, 0, "node tag", &ids[k])) {
                nm_free(ids);
                return NM_ERR;
            }
            if (m->t.ntok != 1) {
                nm_free(ids);
                return nm_fail(m->t.path, m->t.lineno, "node block of entity (%ld, %ld): expected "
                               "%ld node tags, one per line, then the coordinates", dim, tag, nin);
            }
        }
        for (k = 0; k < nin; k++) {
            int want = 3 + (par ? (int)dim : 0);
            if (next_line(m, "$Nodes", "'x y z'")) {
                nm_free(ids);
                return NM_ERR;
            }
            if (m->t.ntok != want) {
                long bad = ids[k];   /* read before the block is freed */
                nm_free(ids);
                return nm_fail(m->t.path, m->t.lineno, "node %ld coordinates: expected %d values, "
                               "found %d", bad, want, m->t.ntok);
            }
            for (d = 0; d < 3; d++)
                if (nm_tok_double(&m->t, d, "node coordinate", &x[d])) {
                    nm_free(ids);
                    return NM_ERR;
                }
            nm_rawmesh_node(m->r, ids[k], x[0], x[1], x[2], m->t.lineno);
        }
    }
    nm_free(ids);
    if (m->r->nnode != n)
        return nm_fail(m->t.path, m->t.lineno, "$Nodes announces %ld nodes, the blocks hold %d",
                       n, m->r->nnode);
    return expect_end(m, "$EndNodes");
}

/* Nodes of an element type; -1 for a type NMAP-C does not know. */
static int type_nodes(long type, int *dim)
{
    switch (type) {
    case 15: *dim = 0; return 1;
    case 1: *dim = 1; return 2;
    case 8: *dim = 1; return 3;
    case 2: *dim = 2; return 3;
    case 3: *dim = 2; return 4;
    case 9: *dim = 2; return 6;
    case 10: *dim = 2; return 9;
    case 16: *dim = 2; return 8;
    case 4: *dim = 3; return 4;
    case 5: *dim = 3; return 8;
    default: *dim = 3; return -1;
    }
}

static void add_member(gmsh *m, int group, long node, int line)
{
    if (m->nmem == m->memcap) {
        m->memcap = m->memcap ? 2 * m->memcap : 256;
        m->mem = nm_realloc(m->mem, (size_t)m->memcap, sizeof *m->mem, "Gmsh group members");
    }
    m->mem[m->nmem].group = group;
    m->mem[m->nmem].node = node;
    m->mem[m->nmem].line = line;
    m->nmem++;
}

/* One element: groups[] are indices into m->g.  A volume element's key is, for now, the
 * index + 1 of its physical volume of smallest tag; rank_volumes turns it into a rank. */
static int element(gmsh *m, long id, long type, const long *nodes, const int *groups, int ngroups)
{
    int dim, nn = type_nodes(type, &dim), k, j, key = 0;
    for (k = 0; k < ngroups; k++) {
        const phys_group *p = &m->g[groups[k]];
        if (p->bc_kind)
            for (j = 0; j < nn; j++) add_member(m, groups[k], nodes[j], m->t.lineno);
        if (dim == 3 && p->dim == 3 && (key == 0 || p->tag < m->g[key - 1].tag)) key = groups[k] + 1;
    }
    if (dim == 3)
        nm_rawmesh_elem(m->r, type == 4 ? NM_ELEM_TET4 : NM_ELEM_HEX8, id, nodes, key, m->t.lineno);
    return NM_OK;
}

static int elem_nodes(gmsh *m, int first, long id, long type, long *nodes)
{
    int dim, nn = type_nodes(type, &dim), k;
    if (nn < 0)
        return nm_fail(m->t.path, m->t.lineno, "element %ld: element type %ld is not supported: "
                       "NMAP models use 4-node tetrahedra (type 4) or 8-node hexahedra (type 5)",
                       id, type);
    if (m->t.ntok != first + nn)
        return nm_fail(m->t.path, m->t.lineno, "element %ld (type %ld): expected %d node ids, "
                       "found %d", id, type, nn, m->t.ntok - first);
    for (k = 0; k < nn; k++)
        if (tok_long(m, first + k, "element node id", &nodes[k])) return NM_ERR;
    return NM_OK;
}

static int read_elements(gmsh *m)
{
    long n, k, nb, b, nin, dim, tag, type, id, ntags, ph;
    long nodes[32];
    int groups[64], ng, j;
    if (m->version == 2) {
        if (next_line(m, "$Elements", "the number of elements") ||
            tok_count(m, 0, "$Elements count", &n))
            return NM_ERR;
        for (k = 0; k < n; k++) {
            int edim;
            if (next_line(m, "$Elements", "'id type ntags tags... nodes...'") ||
                tok_long(m, 0, "element id", &id) || tok_long(m, 1, "element type", &type) ||
                tok_count(m, 2, "element ntags", &ntags))
                return NM_ERR;
            if (ntags > 60 || 3 + ntags > m->t.ntok)
                return nm_fail(m->t.path, m->t.lineno, "element %ld: ntags = %ld does not fit "
                               "the line", id, ntags);
            if (elem_nodes(m, 3 + (int)ntags, id, type, nodes)) return NM_ERR;
            ng = 0;
            if (ntags >= 1) {
                if (tok_long(m, 3, "physical tag", &ph)) return NM_ERR;
                type_nodes(type, &edim);
                if (ph > 0) groups[ng++] = group_index(m, edim, (int)ph);
            }
            if (element(m, id, type, nodes, groups, ng)) return NM_ERR;
        }
        return expect_end(m, "$EndElements");
    }
    if (next_line(m, "$Elements", "'numEntityBlocks numElements minTag maxTag'") ||
        tok_count(m, 0, "numEntityBlocks", &nb) || tok_count(m, 1, "numElements", &n))
        return NM_ERR;
    for (b = 0; b < nb; b++) {
        const entity *e = NULL;
        if (next_line(m, "$Elements", "'entityDim entityTag elementType numElementsInBlock'") ||
            tok_long(m, 0, "entityDim", &dim) || tok_long(m, 1, "entityTag", &tag) ||
            tok_long(m, 2, "elementType", &type) || tok_count(m, 3, "numElementsInBlock", &nin))
            return NM_ERR;
        for (j = 0; j < m->nent; j++)
            if (m->ent[j].dim == dim && m->ent[j].tag == tag) e = &m->ent[j];
        if (!e && m->have_entities)
            return nm_fail(m->t.path, m->t.lineno, "element block: entity (dim %ld, tag %ld) is "
                           "not in $Entities", dim, tag);
        if (!e && m->ng > 0)
            return nm_fail(m->t.path, m->t.lineno, "no $Entities section before $Elements: "
                           "physical groups cannot be mapped to elements in format 4.1");
        ng = 0;
        if (e)
            for (j = 0; j < e->nphys && ng < 64; j++) groups[ng++] = m->ent_phys[e->first + j];
        for (k = 0; k < nin; k++) {
            if (next_line(m, "$Elements", "'tag nodes...'") || tok_long(m, 0, "element tag", &id) ||
                elem_nodes(m, 1, id, type, nodes) || element(m, id, type, nodes, groups, ng))
                return NM_ERR;
        }
    }
    return expect_end(m, "$EndElements");
}

/* name points into the token buffer, which the next line reuses: copy it first. */
static int skip_section(gmsh *m, const char *section)
{
    char end[104], name[96];
    snprintf(name, sizeof name, "%s", section);
    snprintf(end, sizeof end, "$End%s", name + 1);
    for (;;) {
        if (next_line(m, name, end)) return NM_ERR;
        if (strcmp(m->t.tok[0], end) == 0) return NM_OK;
    }
}

static int cmp_member(const void *a, const void *b)
{
    const member *p = a, *q = b;
    if (p->group != q->group) return p->group < q->group ? -1 : 1;
    if (p->node != q->node) return p->node < q->node ? -1 : 1;
    return (p->line > q->line) - (p->line < q->line);
}

/* Boundary conditions: once per (group, node). */
static void emit_bcs(gmsh *m)
{
    int i, k;
    if (m->nmem > 1) qsort(m->mem, (size_t)m->nmem, sizeof *m->mem, cmp_member);
    for (i = 0; i < m->nmem; i++) {
        const member *e = &m->mem[i];
        const phys_group *p = &m->g[e->group];
        if (i > 0 && e->group == m->mem[i - 1].group && e->node == m->mem[i - 1].node) continue;
        if (!p->bc_kind) continue;
        for (k = 0; k < 3; k++)
            if (p->comp[k])
                nm_rawmesh_bc(m->r, e->node, k, p->bc_kind == 3, p->bc_kind == 1 ? 0.0 : p->value[k],
                              e->line, p->what);
    }
}

/* Rank the physical volumes by tag (key 1, 2, ...), name the ranges, and turn the
 * elements' group indices into ranks. */
static void rank_volumes(gmsh *m)
{
    int i, j, nv = 0;
    for (i = 0; i < m->ng; i++) {
        int rank = 1;
        if (m->g[i].dim != 3) continue;
        for (j = 0; j < m->ng; j++)
            if (m->g[j].dim == 3 && m->g[j].tag < m->g[i].tag) rank++;
        m->g[i].key = rank;
        nv++;
    }
    m->r->nkey = nv;
    m->r->keyname = nv ? nm_alloc((size_t)nv, sizeof *m->r->keyname, "Gmsh volume names") : NULL;
    for (i = 0; i < m->ng; i++)
        if (m->g[i].key > 0)
            snprintf(m->r->keyname[m->g[i].key - 1], sizeof m->r->keyname[0],
                     m->g[i].line ? "physical volume %d \"%s\"" : "physical volume %d",
                     m->g[i].tag, m->g[i].name);
    for (i = 0; i < m->r->nelem; i++)
        if (m->r->elem[i].key > 0) m->r->elem[i].key = m->g[m->r->elem[i].key - 1].key;
    m->r->renumber_by_key = 1;
}

int nm_gmsh_read(const char *path, nm_mesh *out)
{
    gmsh m;
    nm_rawmesh r;
    int rc = NM_OK, have_format = 0, have_nodes = 0, have_elements = 0;
    memset(&m, 0, sizeof m);
    nm_mesh_init(out);
    if (nm_text_open(&m.t, path)) return NM_ERR;
    nm_rawmesh_init(&r, path);
    m.r = &r;
    while (rc == NM_OK && nm_text_getline(&m.t)) {
        const char *s;
        if (nm_is_blank(m.t.line) || nm_text_tokens(&m.t) == 0) continue;
        s = m.t.tok[0];
        if (!have_format && strcmp(s, "$MeshFormat") != 0) {
            rc = nm_fail(path, m.t.lineno, "not a Gmsh mesh: expected $MeshFormat, found '%.40s'",
                         m.t.line);
        } else if (strcmp(s, "$MeshFormat") == 0) {
            long ft;
            if ((rc = next_line(&m, "$MeshFormat", "'version file-type data-size'")) != NM_OK) break;
            if (strcmp(m.t.tok[0], "4.1") == 0) m.version = 4;
            else if (strncmp(m.t.tok[0], "2.", 2) == 0) m.version = 2;
            else {
                rc = nm_fail(path, m.t.lineno, "MSH version %s is not supported: save as 2.2 or 4.1 "
                             "(Mesh.MshFileVersion)", m.t.tok[0]);
                break;
            }
            if ((rc = tok_long(&m, 1, "file-type", &ft)) != NM_OK) break;
            if (ft != 0) {
                rc = nm_fail(path, m.t.lineno, "binary .msh files are not supported: save as ASCII "
                             "(Mesh.Binary = 0)");
                break;
            }
            have_format = 1;
            rc = expect_end(&m, "$EndMeshFormat");
        } else if (strcmp(s, "$PhysicalNames") == 0) {
            rc = read_physical_names(&m);
        } else if (strcmp(s, "$Entities") == 0 && m.version == 4) {
            rc = read_entities(&m);
        } else if (strcmp(s, "$Nodes") == 0) {
            if (have_nodes) rc = nm_fail(path, m.t.lineno, "a second $Nodes section");
            else rc = read_nodes(&m);
            have_nodes = 1;
        } else if (strcmp(s, "$Elements") == 0) {
            if (have_elements) rc = nm_fail(path, m.t.lineno, "a second $Elements section");
            else rc = read_elements(&m);
            have_elements = 1;
        } else if (s[0] == '$' && strncmp(s, "$End", 4) != 0) {
            rc = skip_section(&m, s);
        } else {
            rc = nm_fail(path, m.t.lineno, "expected a section such as $Nodes or $Elements, found "
                         "'%.40s'", m.t.line);
        }
    }
    if (rc == NM_OK && !have_format) rc = nm_fail(path, 0, "empty file: not a Gmsh mesh");
    if (rc == NM_OK && !have_nodes) rc = nm_fail(path, 0, "no $Nodes section: the mesh defines no nodes");
    if (rc == NM_OK && !have_elements) rc = nm_fail(path, 0, "no $Elements section");
    if (rc == NM_OK && r.nelem == 0)
        rc = nm_fail(path, 0, "no volume elements (TET4, type 4, or HEX8, type 5): once any "
                     "physical group exists Gmsh saves only the elements of physical groups, so "
                     "define a Physical Volume for the body (or set Mesh.SaveAll = 1)");
    if (rc == NM_OK) {
        rank_volumes(&m);
        emit_bcs(&m);
        rc = nm_rawmesh_build(&r, out);
    }
    if (nm_text_close(&m.t) != NM_OK && rc == NM_OK) {   /* a NUL byte read as the end */
        nm_mesh_free(out);
        rc = NM_ERR;
    }
    nm_rawmesh_free(&r);
    nm_free(m.g);
    nm_free(m.ent);
    nm_free(m.ent_phys);
    nm_free(m.mem);
    return rc;
}
