/* ghosts.c - ghosts.h: which points' P each rank sends where, and the exchange. */
#include <string.h>
#include "error.h"
#include "ghosts.h"
#include "mem.h"

/* Per point L (owner o) and rank q != o that owns a node of L's row, once: L goes from o
 * to q.  Counts this rank's sends per q and receives per o into ns, nr; with fill, also
 * the lists at the offsets. */
static void scan(nm_ghosts *g, const nm_par_map *m, const nm_csr *rows, int *ns, int *nr, int fill)
{
    int me = nm_par_rank(), L, k, q, *mark = nm_alloc((size_t)m->nranks, sizeof(int), "ghost marks");
    for (L = 0; L < m->n; L++) {
        int o = m->owner[L];
        for (k = rows->off[L]; k < rows->off[L + 1]; k++) {
            q = m->owner[rows->idx[k]];
            if (q == o || mark[q] == L + 1) continue;
            mark[q] = L + 1;
            if (o == me) {
                if (fill) g->send[g->send_off[q] + ns[q]] = L;
                ns[q]++;
            } else if (q == me) {
                if (fill) g->recv[g->recv_off[o] + nr[o]] = L;
                nr[o]++;
            }
        }
    }
    nm_free(mark);
}

void nm_ghosts_build(nm_ghosts *g, const nm_par_map *m, const nm_csr *rows, int cut)
{
    int q, *ns = nm_alloc(2 * (size_t)m->nranks, sizeof(int), "ghost counts"), *nr = ns + m->nranks;
    nm_ghosts_free(g);
    g->nranks = m->nranks;
    g->send_off = nm_alloc(2 * ((size_t)m->nranks + 1), sizeof(int), "ghost offsets");
    g->recv_off = g->send_off + m->nranks + 1;
    scan(g, m, rows, ns, nr, 0);
    for (q = 0; q < m->nranks; q++) {
        g->send_off[q + 1] = g->send_off[q] + ns[q];
        g->recv_off[q + 1] = g->recv_off[q] + nr[q];
        ns[q] = nr[q] = 0;
    }
    g->send = nm_alloc((size_t)g->send_off[m->nranks] + 1, sizeof(int), "ghost sends");
    g->recv = nm_alloc((size_t)g->recv_off[m->nranks] + 1, sizeof(int), "ghost receives");
    scan(g, m, rows, ns, nr, 1);
    nm_free(ns);
    g->cut = cut;
}

/* Doubles exchanged with rank q: stride per point and a flag (none with oneself). */
static int seg(const int *off, int q, int stride)
{
    return q == nm_par_rank() ? 0 : stride * (off[q + 1] - off[q]) + 1;
}

int nm_ghosts_share_agree(nm_ghosts *g, const nm_par_map *m, double *data, int stride, int rc)
{
    int q, j, *sc, *rc_, ns = 0, nr = 0;
    size_t pos = 0;
    if (m->nranks == 1 || nm_par_size() == 1) return rc;
    sc = nm_alloc(2 * (size_t)m->nranks, sizeof(int), "ghost exchange counts");
    rc_ = sc + m->nranks;
    for (q = 0; q < m->nranks; q++) {
        sc[q] = seg(g->send_off, q, stride);
        rc_[q] = seg(g->recv_off, q, stride);
        ns += sc[q];
        nr += rc_[q];
    }
    if ((size_t)(ns > nr ? ns : nr) + 1 > g->cap) {
        g->cap = (size_t)(ns > nr ? ns : nr) + 1;
        g->sbuf = nm_realloc(g->sbuf, g->cap, sizeof(double), "ghost exchange");
        g->rbuf = nm_realloc(g->rbuf, g->cap, sizeof(double), "ghost exchange");
    }
    for (q = 0; q < m->nranks; q++) {
        if (!sc[q]) continue;
        for (j = g->send_off[q]; j < g->send_off[q + 1]; j++, pos += (size_t)stride)
            memcpy(g->sbuf + pos, data + (size_t)stride * (size_t)g->send[j], (size_t)stride * sizeof(double));
        g->sbuf[pos++] = rc != NM_OK ? 1.0 : 0.0;
    }
    rc = nm_par_exchange_agree(g->sbuf, sc, g->rbuf, rc_, rc);
    for (q = 0, pos = 0; q < m->nranks && rc == NM_OK; q++) {
        if (!rc_[q]) continue;
        for (j = g->recv_off[q]; j < g->recv_off[q + 1]; j++, pos += (size_t)stride)
            memcpy(data + (size_t)stride * (size_t)g->recv[j], g->rbuf + pos, (size_t)stride * sizeof(double));
        pos++;
    }
    nm_free(sc);
    return rc;
}

double nm_ghosts_bytes(const nm_ghosts *g, int stride)
{
    return 8.0 * ((double)stride * (double)g->recv_off[g->nranks] + (double)(g->nranks - 1));
}

void nm_ghosts_free(nm_ghosts *g)
{
    nm_free(g->send_off);   /* also recv_off */
    nm_free(g->send);
    nm_free(g->recv);
    nm_free(g->sbuf);
    nm_free(g->rbuf);
    memset(g, 0, sizeof *g);
    g->cut = -1;
}
