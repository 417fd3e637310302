# ECOS (ECOSolveR::ECOS_csolve) on the problems exported by `bench_socp --export DIR`.
# Usage: Rscript ecos_bench.R DIR TOL REPS OUT.tsv [CASE]   (appends one line per case to OUT.tsv)
# Time = ECOS's own info$timing["runtime"] (setup + solve, seconds), min over REPS; R start-up and data
# loading are not timed. ECOS modifies G and h in place, so every call gets fresh copies (G + 0, h + 0),
# made before the timed call. cpu_s = user + system CPU time of the ECOS_csolve call (system.time), min
# over REPS: on a shared, overloaded machine CPU time is the fairer comparison.
suppressMessages({library(ECOSolveR); library(Matrix)})
args <- commandArgs(trailingOnly = TRUE)
dir <- args[1]; tol <- as.numeric(args[2]); reps <- as.integer(args[3]); out <- args[4]
only <- if (length(args) >= 5) args[5] else ""
if (!file.exists(out)) cat("case\ttol\tstatus\texitflag\titerations\tobjective\ttime_s\tcpu_s\n", file = out)
for (dimsfile in sort(Sys.glob(file.path(dir, "*.dims.txt")))) {
  if (only != "" && basename(sub("\\.dims\\.txt$", "", dimsfile)) != only) next
  base <- sub("\\.dims\\.txt$", "", dimsfile)
  name <- basename(base)
  d <- scan(dimsfile, quiet = TRUE)
  l <- d[1]; nq <- d[2]; m <- d[3]; n <- d[4]; q <- as.integer(d[5:(4 + nq)])
  T <- matrix(scan(paste0(base, ".G.txt"), quiet = TRUE), ncol = 3, byrow = TRUE)
  G <- sparseMatrix(i = T[, 1], j = T[, 2], x = T[, 3], dims = c(m, n))
  h <- scan(paste0(base, ".h.txt"), quiet = TRUE)
  cc <- scan(paste0(base, ".c.txt"), quiet = TRUE)
  best <- Inf; bestcpu <- Inf; res <- NULL
  ctl <- ecos.control(feastol = tol, abstol = tol, reltol = tol, maxit = 100L, verbose = 0L)
  for (r in seq_len(reps)) {
    G2 <- G + 0; h2 <- h + 0
    st <- system.time(sol <- ECOS_csolve(c = cc, G = G2, h = h2, dims = list(l = as.integer(l), q = q, e = 0L),
                                         control = ctl))
    t <- as.numeric(sol$timing["runtime"])
    bestcpu <- min(bestcpu, as.numeric(st["user.self"] + st["sys.self"]))
    if (t < best) { best <- t; res <- sol }
  }
  cat(sprintf("%s\t%g\t%s\t%d\t%d\t%.12f\t%.6f\t%.6f\n", name, tol, res$infostring,
              as.integer(res$retcodes["exitFlag"]), as.integer(res$retcodes["iter"]), sum(cc * res$x), best, bestcpu),
      file = out, append = TRUE)
  cat(sprintf("ECOS %s tol %g: %s, %d it, %.4f s\n", name, tol, res$infostring, as.integer(res$retcodes["iter"]), best))
}
