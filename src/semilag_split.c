/* semilag_split.c - semilag_split.h: the semi-Lagrangian force assembly split by node
 * owner (issue 12, docs/notes/mpi.md "The split assembly").
 *
 * A record carries the entries of one point's row that fall on the receiver's nodes:
 * the point L and their count c (2 ints), their nodes (c ints, padded to an even count
 * so that the doubles stay 8-byte aligned), then per entry w doubles: f_int's part (3),
 * the stabilization's (3, with it), the particle-mode control's own part and its rest
 * (3 + 3, with it).  A rank's records go in ascending L; points whose rows miss the
 * receiver's nodes send nothing.  The receiver walks L = 0 .. n-1 and takes L's entries
 * from its own row or from the next record of L's owner, so each node's sums run over
 * its points in ascending order from 0.0, as accumulate_point's do (force_semilag.c):
 * the same bits as the serial loop. */
#include <string.h>
#include "error.h"
#include "mem.h"
#include "semilag_split.h"

/* Doubles per entry in a record. */
static int entry_width(const nm_semilag *sl)
{
    return 3 * (1 + (sl->wk.gx.fs != NULL) + 2 * (sl->wk.gx.fha != NULL));
}

static size_t record_bytes(int c, int w)
{
    return 2 * sizeof(int) + sizeof(int) * (size_t)(c + (c & 1)) + sizeof(double) * (size_t)w * (size_t)c;
}

static void send_room(nm_semilag *sl, size_t need)
{
    if (need <= sl->wk.gx.scap) return;
    sl->wk.gx.scap = need + need / 2 + 4096;
    sl->wk.gx.sbuf = nm_realloc(sl->wk.gx.sbuf, sl->wk.gx.scap, 1, "split assembly records");
}

/* The parts of shared entry e (at the candidate offsets of sl->wk.gx) into x. */
static double *put_entry(const nm_semilag *sl, size_t e, double *x)
{
    memcpy(x, sl->wk.gx.f + 3 * e, 3 * sizeof(double));
    x += 3;
    if (sl->wk.gx.fs) {
        memcpy(x, sl->wk.gx.fs + 3 * e, 3 * sizeof(double));
        x += 3;
    }
    if (sl->wk.gx.fha) {
        memcpy(x, sl->wk.gx.fha + 3 * e, 3 * sizeof(double));
        memcpy(x + 3, sl->wk.gx.fhb + 3 * e, 3 * sizeof(double));
        x += 6;
    }
    return x;
}

/* The record of point L (row at candidate offset g, len entries, c of them on rank q's
 * nodes) at `at`; returns its size. */
static size_t pack_record(const nm_semilag *sl, int L, size_t g, int len, int q, const int *owner, int c,
                          unsigned char *at)
{
    const int *nb = sl->wk.gx.nb + g;
    int *hd = (int *)(void *)at, *nbo = hd + 2, k, i = 0;
    double *x = (double *)(void *)(at + 2 * sizeof(int) + sizeof(int) * (size_t)(c + (c & 1)));
    hd[0] = L;
    hd[1] = c;
    for (k = 0; k < len; k++)
        if (owner[nb[k]] == q) {
            nbo[i++] = nb[k];
            x = put_entry(sl, g + (size_t)k, x);
        }
    if (c & 1) nbo[c] = 0;   /* the padding */
    return record_bytes(c, entry_width(sl));
}

void nm_slsplit_pack(nm_semilag *sl, const nm_par_map *m, const int *off, int empty)
{
    nm_semilag_work *w = &sl->wk;
    int me = nm_par_rank(), wd = entry_width(sl), q, j, count;
    const int *mine = nm_par_map_mine(m, &count), *owner = m->owner;
    size_t pos = 0;
    if (!w->gx.scount) {
        w->gx.scount = nm_alloc(2 * (size_t)m->nranks, sizeof(size_t), "split assembly counts");
        w->gx.rcount = w->gx.scount + m->nranks;
    }
    for (q = 0; q < m->nranks; q++) {
        size_t at = pos;
        for (j = 0; j < count && q != me && !empty; j++) {
            int L = mine[j], len = w->gx.len[L], c = 0, k;
            size_t g = (size_t)off[L];
            const int *nb = w->gx.nb + g;
            for (k = 0; k < len; k++) c += owner[nb[k]] == q;
            if (!c) continue;
            send_room(sl, pos + record_bytes(c, wd));
            pos += pack_record(sl, L, g, len, q, owner, c, w->gx.sbuf + pos);
        }
        w->gx.scount[q] = pos - at;
    }
    send_room(sl, 1);
}

void nm_slsplit_send(nm_semilag *sl)
{
    nm_par_exchange_known(sl->wk.gx.sbuf, sl->wk.gx.scount, &sl->wk.gx.rbuf, &sl->wk.gx.rcap, sl->wk.gx.rcount);
}

/* Node I's share of one entry, its parts at f (stride 3), fs, fha, fhb (NULL: absent):
 * accumulate_point's sums, per entry. */
static void add_entry(nm_semilag *sl, size_t I, const double *f, const double *fs, const double *fha,
                      const double *fhb, double *fint)
{
    int i;
    for (i = 0; i < 3; i++) fint[3 * I + i] += f[i];
    if (fs)
        for (i = 0; i < 3; i++) sl->st.fstab[3 * I + i] += fs[i];
    if (fha)
        for (i = 0; i < 3; i++) {
            sl->st.fhg[3 * I + i] += fha[i];
            sl->st.fhg[3 * I + i] += fhb[i];
        }
}

/* The entries of this rank's own row of L (candidate offset g) on its own nodes. */
static void add_own_row(nm_semilag *sl, const int *owner, int me, int L, size_t g, double *fint)
{
    const nm_semilag_work *w = &sl->wk;
    int k;
    for (k = 0; k < w->gx.len[L]; k++) {
        size_t e = g + (size_t)k, I = (size_t)w->gx.nb[e];
        if (owner[I] != me || w->gx.pure[I]) continue;   /* pure: summed in the point loop */
        add_entry(sl, I, w->gx.f + 3 * e, w->gx.fs ? w->gx.fs + 3 * e : NULL, w->gx.fha ? w->gx.fha + 3 * e : NULL,
                  w->gx.fhb ? w->gx.fhb + 3 * e : NULL, fint);
    }
}

/* A received record at `at` (its point already matched); returns its size. */
static size_t add_record(nm_semilag *sl, const unsigned char *at, double *fint)
{
    const int *hd = (const int *)(const void *)at, *nb = hd + 2;
    int c = hd[1], wd = entry_width(sl), k;
    const double *x = (const double *)(const void *)(at + 2 * sizeof(int) + sizeof(int) * (size_t)(c + (c & 1)));
    for (k = 0; k < c; k++, x += wd) {
        const double *fs = sl->wk.gx.fs ? x + 3 : NULL, *fha = sl->wk.gx.fha ? x + (fs ? 6 : 3) : NULL;
        add_entry(sl, (size_t)nb[k], x, fs, fha, fha ? fha + 3 : NULL, fint);
    }
    return record_bytes(c, wd);
}

/* The bytes by the formula: w doubles per node of another rank and one flag per other
 * rank (the extras counted by the caller). */
double nm_slsplit_share(nm_semilag *sl, nm_par_map *m, double *fint, const double *extra, int ne, double *all_extra)
{
    int w = 3 * (1 + (sl->st.fstab != NULL) + (sl->st.fhg != NULL)), me = nm_par_rank(), j, count, I;
    const int *mine = nm_par_map_mine(m, &count);
    double *x;
    if (!sl->wk.gx.nodes) sl->wk.gx.nodes = nm_alloc(9 * (size_t)m->n + 1, sizeof(double), "split assembly node sums");
    x = sl->wk.gx.nodes;
    for (j = 0; j < count; j++) {
        size_t i = (size_t)mine[j];
        memcpy(x + w * i, fint + 3 * i, 3 * sizeof(double));
        if (sl->st.fstab) memcpy(x + w * i + 3, sl->st.fstab + 3 * i, 3 * sizeof(double));
        if (sl->st.fhg) memcpy(x + w * i + w - 3, sl->st.fhg + 3 * i, 3 * sizeof(double));
    }
    (void)nm_par_share_rows_extra(m, x, w, NULL, NM_OK, extra, ne, all_extra);
    for (I = 0; I < m->n; I++) {
        size_t i = (size_t)I;
        if (m->owner[I] == me) continue;
        memcpy(fint + 3 * i, x + w * i, 3 * sizeof(double));
        if (sl->st.fstab) memcpy(sl->st.fstab + 3 * i, x + w * i + 3, 3 * sizeof(double));
        if (sl->st.fhg) memcpy(sl->st.fhg + 3 * i, x + w * i + w - 3, 3 * sizeof(double));
    }
    return 8.0 * ((double)w * (double)(m->n - count) + (double)(m->nranks - 1));
}

double nm_slsplit_accumulate(nm_semilag *sl, const nm_par_map *m, const int *off, double *fint)
{
    int me = nm_par_rank(), q, L;
    size_t *pos = nm_alloc(2 * (size_t)m->nranks, sizeof(size_t), "split assembly positions"), *end = pos + m->nranks;
    double bytes = 0.0;
    for (q = 0; q < m->nranks; q++) {
        pos[q] = q ? end[q - 1] : 0;
        end[q] = pos[q] + sl->wk.gx.rcount[q];
    }
    for (L = 0; L < m->n; L++) {
        int o = m->owner[L];
        if (o == me) add_own_row(sl, m->owner, me, L, (size_t)off[L], fint);
        else if (pos[o] < end[o] && ((const int *)(const void *)(sl->wk.gx.rbuf + pos[o]))[0] == L) {
            size_t b = add_record(sl, sl->wk.gx.rbuf + pos[o], fint);
            pos[o] += b;
            bytes += (double)b;
        }
    }
    nm_free(pos);
    return bytes;
}
