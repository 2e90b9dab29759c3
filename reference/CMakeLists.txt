# cdi::reference — SUNDIALS CVODE reference (filled in by the reference work).
