# ECOS (ECOSolveR::ECOS_csolve) on one problem exported by `bench_socp_cbf --export` (bench_common.h:
# BASE.G/h/c/dims.txt, and BASE.A/b/p.txt when it has equality rows). Used by run_cblib.sh.
# Usage: Rscript ecos_cblib.R BASE TOL [REPS]
# Prints one tab-separated line: status exitflag iterations objective(c'x, minimization form) runtime_s cpu_s
#   runtime_s: ECOS's own info$timing["runtime"] (setup + solve); cpu_s: user + system CPU time of the
#   ECOS_csolve call (system.time). R start-up and data loading are not timed.
suppressMessages({library(ECOSolveR); library(Matrix)})
args <- commandArgs(trailingOnly = TRUE)
base <- args[1]; tol <- as.numeric(args[2])
d <- scan(paste0(base, ".dims.txt"), quiet = TRUE)
l <- d[1]; nq <- d[2]; m <- d[3]; n <- d[4]
q <- if (nq > 0) as.integer(d[5:(4 + nq)]) else NULL
T <- matrix(scan(paste0(base, ".G.txt"), quiet = TRUE), ncol = 3, byrow = TRUE)
G <- sparseMatrix(i = T[, 1], j = T[, 2], x = T[, 3], dims = c(m, n))
h <- scan(paste0(base, ".h.txt"), quiet = TRUE)
cc <- scan(paste0(base, ".c.txt"), quiet = TRUE)
A <- NULL; b <- numeric(0)
if (file.exists(paste0(base, ".p.txt"))) {
  p <- scan(paste0(base, ".p.txt"), quiet = TRUE)
  TA <- matrix(scan(paste0(base, ".A.txt"), quiet = TRUE), ncol = 3, byrow = TRUE)
  A <- sparseMatrix(i = TA[, 1], j = TA[, 2], x = TA[, 3], dims = c(p, n))
  b <- scan(paste0(base, ".b.txt"), quiet = TRUE)
}
ctl <- ecos.control(feastol = tol, abstol = tol, reltol = tol, maxit = 100L, verbose = 0L)
dims <- list(l = as.integer(l), q = q, e = 0L)
# REPS solves (argument 3, default 1), the least CPU time kept (ours: bench_socp_cbf --reps, the same).
reps <- if (length(args) >= 3) as.integer(args[3]) else 1L
st <- NULL
for (r in seq_len(reps)) {
  t1 <- system.time(sol <- if (is.null(A)) ECOS_csolve(c = cc, G = G, h = h, dims = dims, control = ctl)
                           else ECOS_csolve(c = cc, G = G, h = h, dims = dims, A = A, b = b, control = ctl))
  if (is.null(st) || t1["user.self"] + t1["sys.self"] < st["user.self"] + st["sys.self"]) st <- t1
}
cat(sprintf("%s\t%d\t%d\t%.17g\t%.6f\t%.6f\n", gsub(" ", "_", sol$infostring),
            as.integer(sol$retcodes["exitFlag"]), as.integer(sol$retcodes["iter"]), sum(cc * sol$x),
            as.numeric(sol$timing["runtime"]), as.numeric(st["user.self"] + st["sys.self"])))
