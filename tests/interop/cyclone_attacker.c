/* A hostile Cyclone DDS participant (docs/security.md, issue 18): what another DDS stack on the same
 * domain can send at a run, with the types idlc generates from idl/scantwin_msgs.idl and no
 * credentials at all (Debian's Cyclone DDS, no DDS-Security configured).
 *
 *   cyclone_attacker DOMAIN RUN_ID
 *
 * Every 50 ms until SIGTERM/SIGINT it publishes on scantwin/filters a filter set (design ids 500,
 * 501, ...; designer 'designer', a self-declared name; alternately EMPTY, which would undo the
 * designer's filter, and a plausible x filter at 6 Hz) and on scantwin/errors an error chunk of
 * plausible scan data (scan 1, region 1 of 4, 100 samples of 6 axes), both carrying RUN_ID. QoS as
 * ScanTwin's readers request (docs/cyclonedds.md): RELIABLE; filters TRANSIENT_LOCAL; XCDR1; AUTOMATIC
 * liveliness, lease 1 s.
 * Then it prints "cyclone attack: N filter sets, M error chunks written, F filter readers, E error
 * readers matched at most" and exits 0 (1 on a DDS error, message on stderr).
 */
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "scantwin_msgs.h"

static volatile sig_atomic_t stop = 0;
static void on_signal(int s) { (void)s; stop = 1; }

static void fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_attacker: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static dds_entity_t make_writer(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* name, int latched) {
  dds_entity_t topic = dds_create_topic(pp, desc, name, NULL, NULL);
  if (topic < 0) fail(name, topic);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, latched ? 1 : 64);
  /* ScanTwin's readers request AUTOMATIC liveliness with a 1 s lease: a writer must offer <= 1 s */
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  dds_entity_t w = dds_create_writer(pp, topic, q, NULL);
  if (w < 0) fail(name, w);
  dds_delete_qos(q);
  return w;
}

static int32_t matched(dds_entity_t w) {
  dds_publication_matched_status_t st;
  return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK ? (int32_t)st.current_count : 0;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: cyclone_attacker DOMAIN RUN_ID\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)strtoul(argv[1], NULL, 10);
  const uint64_t run_id = strtoull(argv[2], NULL, 10);
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);

  dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) fail("dds_create_participant", pp);
  const dds_entity_t wf = make_writer(pp, &scantwin_msg_FilterSet_desc, "scantwin/filters", 1);
  const dds_entity_t we = make_writer(pp, &scantwin_msg_ErrorChunk_desc, "scantwin/errors", 0);

  scantwin_msg_PeakFilter x_filter = {2.0 * M_PI * 6.0, 1.0, 0.01};
  double samples[6 * 100];
  for (int i = 0; i < 6 * 100; ++i) samples[i] = 10.0 * sin(0.01 * i);
  unsigned long long sets = 0, chunks = 0;
  int32_t max_f = 0, max_e = 0;
  for (uint32_t id = 500; !stop; ++id) {
    scantwin_msg_FilterSet f;
    memset(&f, 0, sizeof f);
    f.run_id = run_id;
    f.design_id = id;
    f.designer = "designer";
    f.frf_id = 1;
    f.based_on_scan = 1;
    if (id % 2 == 1) {
      f.axes[0].filters._length = f.axes[0].filters._maximum = 1;
      f.axes[0].filters._buffer = &x_filter;
    }
    if (dds_write(wf, &f) == DDS_RETCODE_OK) ++sets;
    scantwin_msg_ErrorChunk c;
    memset(&c, 0, sizeof c);
    c.run_id = run_id;
    c.sequence_number = id - 500;
    c.scan_id = 1;
    c.region = 1;
    c.regions_in_scan = 4;
    c.first_sample = 0;
    c.region_samples = 100;
    c.sample_period_s = 1e-3;
    c.samples._length = c.samples._maximum = 6 * 100;
    c.samples._buffer = samples;
    if (dds_write(we, &c) == DDS_RETCODE_OK) ++chunks;
    if (matched(wf) > max_f) max_f = matched(wf);
    if (matched(we) > max_e) max_e = matched(we);
    const struct timespec nap = {0, 50000000};
    nanosleep(&nap, NULL);
  }
  printf("cyclone attack: %llu filter sets, %llu error chunks written, %" PRId32 " filter readers, %" PRId32
         " error readers matched at most\n",
         sets, chunks, max_f, max_e);
  fflush(stdout);
  dds_delete(pp);
  return 0;
}
