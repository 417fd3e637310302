/* A Cyclone DDS C subscriber of ScanTwin's topics (docs/cyclonedds.md): what a user of another DDS
 * stack writes, with the types idlc generates from idl/scantwin_msgs.idl and nothing of ScanTwin's code.
 *
 *   cyclone_subscriber DOMAIN OUT_DIR
 *
 * Reads scantwin/frf, scantwin/errors and scantwin/filters until SIGTERM/SIGINT and writes what it
 * received into OUT_DIR, every double as C99 hex float (%a, exact):
 *   frf.txt        frf_id measured source K, then per point: freq_hz, P re[36], P im[36], C re[6], C im[6]
 *   errors.txt     per chunk: scan_id region regions_in_scan first_sample region_samples design_id
 *                  sample_period_s n, then the n*6 samples (sample-major, as on the wire)
 *   filters.txt    per filter set: design_id designer frf_id based_on_scan, then per axis: alpha
 *                  predicted_rms_without predicted_rms_with n and n x (omega_rad_s rho eta), then m and
 *                  m x (alpha sections) of the axis' cascade stages (alpha_stages)
 *   encodings.txt  per topic: samples seen and the first 2 bytes (encapsulation id) of each: 0x0001
 *                  CDR_LE = XCDR1 little endian (what ScanTwin promises), 0x0007 / 0x0009 = XCDR2
 *   ready          created once the readers exist (the test starts `twin run` after it)
 * Exit status: 0 after a signal, 1 on a DDS error (message on stderr).
 */
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "dds/ddsi/ddsi_serdata.h"
#include "scantwin_msgs.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int s) { (void)s; stop = 1; }

static void fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_subscriber: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static FILE* open_out(const char* dir, const char* name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "cyclone_subscriber: %s: cannot write\n", path);
    exit(1);
  }
  return f;
}

/* A typed reader and a CDR reader of one topic: the second sees the serialized bytes, to check the
 * encoding on the wire. */
typedef struct {
  const char* name;
  dds_entity_t typed, raw;
  unsigned long long count, xcdr1, other;
  unsigned first_id;
} Sub;

static void make_sub(Sub* s, dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* name, int latched) {
  dds_entity_t topic = dds_create_topic(pp, desc, name, NULL, NULL);
  if (topic < 0) fail(name, topic);
  dds_qos_t* q = dds_create_qos();
  /* QoS per topic (docs/cyclonedds.md): RELIABLE everywhere; the latched topics keep the last sample
   * for late joiners (TRANSIENT_LOCAL); the error stream is VOLATILE, read without loss (KEEP_ALL). */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  s->name = name;
  s->typed = dds_create_reader(pp, topic, q, NULL);
  if (s->typed < 0) fail(name, s->typed);
  s->raw = dds_create_reader(pp, topic, q, NULL);
  if (s->raw < 0) fail(name, s->raw);
  dds_delete_qos(q);
}

static void drain_raw(Sub* s) {
  struct ddsi_serdata* sd[16];
  dds_sample_info_t si[16];
  dds_return_t n;
  while ((n = dds_takecdr(s->raw, sd, 16, si, DDS_ANY_STATE)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (si[i].valid_data) {
        unsigned char hdr[2];
        ddsi_serdata_to_ser(sd[i], 0, 2, hdr);
        const unsigned id = (unsigned)hdr[0] << 8 | hdr[1];
        if (s->count == 0) s->first_id = id;
        ++s->count;
        if (id == 0x0001) ++s->xcdr1; else ++s->other;
      }
      ddsi_serdata_unref(sd[i]);
    }
  }
  if (n < 0) fail(s->name, n);
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: cyclone_subscriber DOMAIN OUT_DIR\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)strtoul(argv[1], NULL, 10);
  const char* dir = argv[2];
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);

  dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) fail("dds_create_participant", pp);
  Sub frf = {0}, err = {0}, flt = {0};
  make_sub(&frf, pp, &scantwin_msg_FrequencyResponse_desc, "scantwin/frf", 1);
  make_sub(&err, pp, &scantwin_msg_ErrorChunk_desc, "scantwin/errors", 0);
  make_sub(&flt, pp, &scantwin_msg_FilterSet_desc, "scantwin/filters", 1);
  fclose(open_out(dir, "ready"));

  FILE* ff = open_out(dir, "frf.txt");
  FILE* fe = open_out(dir, "errors.txt");
  FILE* fl = open_out(dir, "filters.txt");
  void* samples[8] = {0};
  dds_sample_info_t info[8];
  while (!stop) {
    dds_return_t n;
    while ((n = dds_take(frf.typed, samples, info, 8, 8)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const scantwin_msg_FrequencyResponse* m = samples[i];
        const uint32_t K = m->freq_hz._length;
        fprintf(ff, "%" PRIu32 " %d %s %" PRIu32 "\n", m->frf_id, (int)m->measured, m->source, K);
        for (uint32_t k = 0; k < K; ++k) {
          fprintf(ff, "%a", m->freq_hz._buffer[k]);
          for (int j = 0; j < 36; ++j) fprintf(ff, " %a", m->plant_re._buffer[36 * k + j]);
          for (int j = 0; j < 36; ++j) fprintf(ff, " %a", m->plant_im._buffer[36 * k + j]);
          for (int j = 0; j < 6; ++j) fprintf(ff, " %a", m->controller_re._buffer[6 * k + j]);
          for (int j = 0; j < 6; ++j) fprintf(ff, " %a", m->controller_im._buffer[6 * k + j]);
          fputc('\n', ff);
        }
      }
      dds_return_loan(frf.typed, samples, n);
    }
    if (n < 0) fail("take scantwin/frf", n);
    while ((n = dds_take(err.typed, samples, info, 8, 8)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const scantwin_msg_ErrorChunk* m = samples[i];
        const uint32_t len = m->samples._length;
        fprintf(fe, "%" PRIu32 " %" PRIu32 " %" PRIu32 " %" PRIu64 " %" PRIu32 " %" PRIu32 " %a %" PRIu32 "\n",
                m->scan_id, m->region, m->regions_in_scan, m->first_sample, m->region_samples, m->design_id,
                m->sample_period_s, len / 6);
        for (uint32_t j = 0; j < len; ++j) fprintf(fe, j + 1 < len ? "%a " : "%a\n", m->samples._buffer[j]);
      }
      dds_return_loan(err.typed, samples, n);
    }
    if (n < 0) fail("take scantwin/errors", n);
    while ((n = dds_take(flt.typed, samples, info, 8, 8)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const scantwin_msg_FilterSet* m = samples[i];
        fprintf(fl, "%" PRIu32 " %s %" PRIu32 " %" PRIu32 "\n", m->design_id, m->designer, m->frf_id, m->based_on_scan);
        for (int a = 0; a < 6; ++a) {
          const scantwin_msg_AxisFilters* x = &m->axes[a];
          fprintf(fl, "%a %a %a %" PRIu32, x->alpha, x->predicted_rms_without, x->predicted_rms_with, x->filters._length);
          for (uint32_t j = 0; j < x->filters._length; ++j)
            fprintf(fl, " %a %a %a", x->filters._buffer[j].omega_rad_s, x->filters._buffer[j].rho,
                    x->filters._buffer[j].eta);
          /* alpha per cascade stage (issue 20): count, then alpha and sections of each */
          fprintf(fl, " %" PRIu32, x->alpha_stages._length);
          for (uint32_t j = 0; j < x->alpha_stages._length; ++j)
            fprintf(fl, " %a %" PRIu32, x->alpha_stages._buffer[j].alpha, x->alpha_stages._buffer[j].sections);
          fputc('\n', fl);
        }
      }
      dds_return_loan(flt.typed, samples, n);
    }
    if (n < 0) fail("take scantwin/filters", n);
    drain_raw(&frf);
    drain_raw(&err);
    drain_raw(&flt);
    const struct timespec nap = {0, 2000000};  /* 2 ms: the error stream runs ~1,400 chunks/s at most */
    nanosleep(&nap, NULL);
  }
  fclose(ff);
  fclose(fe);
  fclose(fl);
  FILE* fc = open_out(dir, "encodings.txt");
  const Sub* subs[3] = {&frf, &err, &flt};
  for (int i = 0; i < 3; ++i)
    fprintf(fc, "%s %llu xcdr1 %llu other %llu first 0x%04x\n", subs[i]->name, subs[i]->count, subs[i]->xcdr1,
            subs[i]->other, subs[i]->first_id);
  fclose(fc);
  dds_delete(pp);
  return 0;
}
