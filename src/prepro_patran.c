/* prepro_patran.c - Patran 2.5 neutral file reader (the manual's mesh format, ch. 2).
 *
 * Every packet is a header card (I2, 8I8) = IT ID IV KC N1..N5 followed by KC data
 * cards.  Read: 25 title, 26 summary, 01 node (3E16.9 coordinates), 02 element (HEX8,
 * shape 8 with 8 nodes; TET4, shape 5 with 4 nodes; node lists 10I8 per card),
 * 07 nodal force and 08 nodal displacement (card (I8, 6I1) = CID, ICOMP flags, then one
 * E16.9 value per flagged component), 99 end.  Other packets are skipped by their card
 * count; 2-D and 1-D elements (bar, tri, quad) are skipped with a warning.  Cards are
 * parsed by columns, since writers let fields touch.  Every malformed card is an error
 * with its line number.  Calls: textio, error, prepro_mesh.
 */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "error.h"
#include "mem.h"
#include "prepro_mesh.h"
#include "textio.h"

/* Columns [col, col+width) of line (1-based col), trimmed into buf; 0 when the field
 * lies beyond the end of the line. */
static int field(const char *line, int col, int width, char *buf, size_t cap)
{
    size_t n = strlen(line), a = (size_t)(col - 1), b = a + (size_t)width, k = 0;
    if (a >= n) {
        buf[0] = '\0';
        return 0;
    }
    if (b > n) b = n;
    while (a < b && isspace((unsigned char)line[a])) a++;
    while (b > a && isspace((unsigned char)line[b - 1])) b--;
    for (; a < b && k + 1 < cap; a++) buf[k++] = line[a];
    buf[k] = '\0';
    return 1;
}

/* An integer field; blank is 0 (Fortran) when blank_ok. */
static int int_field(nm_text *t, int col, int width, int blank_ok, const char *what, long *v)
{
    char buf[40];
    field(t->line, col, width, buf, sizeof buf);
    if (buf[0] == '\0') {
        if (blank_ok) {
            *v = 0;
            return NM_OK;
        }
        return nm_fail(t->path, t->lineno, "%s: expected an integer in columns %d-%d, found "
                       "nothing", what, col, col + width - 1);
    }
    if (!nm_parse_long(buf, v))
        return nm_fail(t->path, t->lineno, "%s: expected an integer in columns %d-%d, found '%s'",
                       what, col, col + width - 1, buf);
    return NM_OK;
}

static int real_field(nm_text *t, int col, const char *what, double *v)
{
    char buf[40];
    field(t->line, col, 16, buf, sizeof buf);
    if (buf[0] == '\0')
        return nm_fail(t->path, t->lineno, "%s: expected a number (E16.9) in columns %d-%d, "
                       "found nothing", what, col, col + 15);
    if (!nm_parse_double(buf, v))
        return nm_fail(t->path, t->lineno, "%s: expected a number (E16.9) in columns %d-%d, "
                       "found '%s'%s", what, col, col + 15, buf, nm_number_why(buf));
    return NM_OK;
}

typedef struct {
    long it, id, iv, kc, n[5];
    int line;
} header;

static const char *packet_name(long it)
{
    switch (it) {
    case 1: return "node";
    case 2: return "element";
    case 7: return "nodal force";
    case 8: return "nodal displacement";
    case 25: return "title";
    case 26: return "summary";
    default: return "packet";
    }
}

/* Next data card of packet h (k of KC); running off the end is "truncated". */
static int data_card(nm_text *t, const header *h, int k)
{
    if (nm_text_getline(t)) return NM_OK;
    return nm_fail(t->path, t->lineno, "truncated file: it ends inside packet %02ld (%s %ld, "
                   "header at line %d), which announces %ld data cards; found %d", h->it,
                   packet_name(h->it), h->id, h->line, h->kc, k);
}

static int read_header(nm_text *t, header *h)
{
    int k;
    h->line = t->lineno;
    if (strlen(t->line) < 26 || int_field(t, 1, 2, 0, "packet header IT", &h->it))
        return nm_fail(t->path, t->lineno, "expected a packet header card 'IT ID IV KC N1..N5' "
                       "(format I2, 8I8), found '%.40s'", t->line);
    if (int_field(t, 3, 8, 1, "packet header ID", &h->id) ||
        int_field(t, 11, 8, 1, "packet header IV", &h->iv) ||
        int_field(t, 19, 8, 1, "packet header KC (data card count)", &h->kc))
        return NM_ERR;
    for (k = 0; k < 5; k++)
        if (int_field(t, 27 + 8 * k, 8, 1, "packet header N1..N5", &h->n[k])) return NM_ERR;
    if (h->kc < 0 || h->kc > 100000)
        return nm_fail(t->path, t->lineno, "packet %02ld: data card count KC: expected 0 to "
                       "100000, found %ld", h->it, h->kc);
    return NM_OK;
}

/* Packet 01: coordinates on card 1, card 2 (ICF GTYPE NDF CONFIG CID PSPC) not needed. */
static int packet_node(nm_text *t, const header *h, nm_rawmesh *r)
{
    double x[3];
    int line, k;
    if (h->kc < 2)
        return nm_fail(t->path, h->line, "node packet 01 (node %ld): expected KC = 2 data cards, "
                       "found %ld", h->id, h->kc);
    if (h->id <= 0)
        return nm_fail(t->path, h->line, "node packet 01: expected a node id > 0, found %ld", h->id);
    if (data_card(t, h, 0)) return NM_ERR;
    line = t->lineno;
    if (real_field(t, 1, "node X", &x[0]) || real_field(t, 17, "node Y", &x[1]) ||
        real_field(t, 33, "node Z", &x[2]))
        return NM_ERR;
    for (k = 1; k < h->kc; k++)
        if (data_card(t, h, k)) return NM_ERR;
    nm_rawmesh_node(r, h->id, x[0], x[1], x[2], line);
    return NM_OK;
}

static int packet_element(nm_text *t, const header *h, nm_rawmesh *r, int *skipped)
{
    long nodes, ids[32], v;
    int k, card, kind = NM_ELEM_NONE, line;
    if (h->kc < 1)
        return nm_fail(t->path, h->line, "element packet 02 (element %ld): expected at least "
                       "one data card, found KC = 0", h->id);
    if (data_card(t, h, 0)) return NM_ERR;
    if (int_field(t, 1, 8, 0, "element card: NODES", &nodes)) return NM_ERR;
    if (nodes < 1 || nodes > 32)
        return nm_fail(t->path, t->lineno, "element %ld: NODES: expected 1 to 32, found %ld",
                       h->id, nodes);
    if (h->kc < 1 + (nodes + 9) / 10)
        return nm_fail(t->path, h->line, "element %ld: KC = %ld data cards cannot hold %ld node "
                       "ids (need %ld)", h->id, h->kc, nodes, 1 + (nodes + 9) / 10);
    line = t->lineno;
    for (k = 0; k < nodes; k++) {
        if (k % 10 == 0 && data_card(t, h, 1 + k / 10)) return NM_ERR;
        if (int_field(t, 1 + 8 * (k % 10), 8, 0, "element node id", &v)) return NM_ERR;
        ids[k] = v;
    }
    for (card = 1 + (int)((nodes + 9) / 10); card < h->kc; card++)   /* associated data */
        if (data_card(t, h, card)) return NM_ERR;
    if (h->iv == 8 && nodes == 8) kind = NM_ELEM_HEX8;
    else if (h->iv == 5 && nodes == 4) kind = NM_ELEM_TET4;
    else if (h->iv >= 2 && h->iv <= 4) {   /* bar, tri, quad: faces and edges */
        (*skipped)++;
        return NM_OK;
    } else {
        return nm_fail(t->path, h->line, "element %ld: shape %ld with %ld nodes is not supported: "
                       "NMAP models use 8-node hexahedra (shape 8) or 4-node tetrahedra (shape 5)",
                       h->id, h->iv, nodes);
    }
    for (k = 0; k < nodes; k++)
        if (ids[k] <= 0)
            return nm_fail(t->path, line, "element %ld: expected node ids > 0, found %ld", h->id, ids[k]);
    nm_rawmesh_elem(r, kind, h->id, ids, 0, line);
    return NM_OK;
}

/* Packets 07 and 08: (I8, 6I1) CID ICOMP, then the flagged values, 5E16.9 per card. */
static int packet_load(nm_text *t, const header *h, nm_rawmesh *r, int *rotational)
{
    static const char *what_force = "packet 07 (nodal force)";
    static const char *what_disp = "packet 08 (nodal displacement)";
    int flag[6], k, nval = 0, card = 1, slot = 0;
    long cid;
    if (h->kc < 2)
        return nm_fail(t->path, h->line, "packet %02ld (node %ld): expected KC >= 2 data cards, "
                       "found %ld", h->it, h->id, h->kc);
    if (data_card(t, h, 0)) return NM_ERR;
    if (int_field(t, 1, 8, 1, "CID (coordinate frame)", &cid)) return NM_ERR;
    if (cid != 0)
        return nm_fail(t->path, t->lineno, "packet %02ld (node %ld): coordinate frame CID = %ld "
                       "is not supported: give the values in the global frame (CID = 0)",
                       h->it, h->id, cid);
    for (k = 0; k < 6; k++) {
        size_t n = strlen(t->line);
        char ch = (size_t)(8 + k) < n ? t->line[8 + k] : ' ';
        if (ch != '0' && ch != '1' && ch != ' ')
            return nm_fail(t->path, t->lineno, "packet %02ld (node %ld): ICOMP flags: expected 0 "
                           "or 1 in column %d, found '%c'", h->it, h->id, 9 + k, ch);
        flag[k] = ch == '1';
        nval += flag[k];
    }
    if (nval == 0)
        return nm_fail(t->path, t->lineno, "packet %02ld (node %ld): ICOMP flags (columns 9-14): "
                       "expected at least one 1", h->it, h->id);
    if (h->kc - 1 < (nval + 4) / 5)
        return nm_fail(t->path, h->line, "packet %02ld (node %ld): KC = %ld cannot hold %d values",
                       h->it, h->id, h->kc, nval);
    if (data_card(t, h, card)) return NM_ERR;
    for (k = 0; k < 6; k++) {
        double v;
        if (!flag[k]) continue;
        if (slot == 5) {
            if (data_card(t, h, ++card)) return NM_ERR;
            slot = 0;
        }
        if (real_field(t, 1 + 16 * slot, h->it == 7 ? "nodal force value" : "nodal displacement value", &v))
            return NM_ERR;
        slot++;
        if (k >= 3) {
            (*rotational)++;
            continue;
        }
        nm_rawmesh_bc(r, h->id, k, h->it == 7, v, h->line, h->it == 7 ? what_force : what_disp);
    }
    for (card++; card < h->kc; card++)
        if (data_card(t, h, card)) return NM_ERR;
    return NM_OK;
}

int nm_patran_read(const char *path, nm_mesh *m)
{
    nm_text t;
    nm_rawmesh r;
    header h;
    int rc = NM_OK, ended = 0, skipped = 0, rotational = 0, k;
    long sum_nodes = 0, sum_elems = 0;
    int nnode_pk = 0, nelem_pk = 0;
    nm_mesh_init(m);
    if (nm_text_open(&t, path)) return NM_ERR;
    nm_rawmesh_init(&r, path);
    while (rc == NM_OK && nm_text_getline(&t)) {
        if (nm_is_blank(t.line)) continue;
        if ((rc = read_header(&t, &h)) != NM_OK) break;
        switch (h.it) {
        case 1:
            nnode_pk++;
            rc = packet_node(&t, &h, &r);
            break;
        case 2:
            nelem_pk++;
            rc = packet_element(&t, &h, &r, &skipped);
            break;
        case 7:
        case 8:
            rc = packet_load(&t, &h, &r, &rotational);
            break;
        case 99:
            ended = 1;
            break;
        default:   /* 25 title, 26 summary, and the packets NMAP does not need */
            if (h.it == 26) {
                sum_nodes = h.n[0];
                sum_elems = h.n[1];
            }
            for (k = 0; rc == NM_OK && k < h.kc; k++) rc = data_card(&t, &h, k);
            break;
        }
        if (ended) break;
    }
    if (rc == NM_OK && !ended)
        rc = nm_fail(path, t.lineno, "truncated file: it ends at line %d without the end "
                     "packet 99", t.lineno);
    if (rc == NM_OK && nnode_pk == 0)
        rc = nm_fail(path, 0, "no node packets (type 01): the neutral file defines no nodes");
    if (rc == NM_OK && r.nelem == 0)
        rc = nm_fail(path, 0, "no HEX8 or TET4 element packets (type 02)%s",
                     nelem_pk ? ": only bar, triangle or quadrilateral elements" : "");
    if (rc == NM_OK && sum_nodes > 0 && sum_nodes != nnode_pk)
        nm_warn(path, 0, "the summary packet 26 announces %ld nodes, the file defines %d",
                sum_nodes, nnode_pk);
    if (rc == NM_OK && sum_elems > 0 && sum_elems != nelem_pk)
        nm_warn(path, 0, "the summary packet 26 announces %ld elements, the file defines %d",
                sum_elems, nelem_pk);
    if (rc == NM_OK && skipped)
        nm_warn(path, 0, "%d bar, triangle or quadrilateral elements skipped (not solid)", skipped);
    if (rc == NM_OK && rotational)
        nm_warn(path, 0, "%d rotational load/constraint components ignored (RKPM nodes have "
                "translations only)", rotational);
    if (nm_text_close(&t) != NM_OK) rc = NM_ERR;   /* a NUL byte read as the end */
    if (rc == NM_OK) rc = nm_rawmesh_build(&r, m);
    nm_rawmesh_free(&r);
    return rc;
}
