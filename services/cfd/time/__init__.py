"""Time integration: steady (local time stepping, LU-SGS), explicit SSP-RK3, dual time (BDF2)."""
