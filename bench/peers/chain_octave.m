% Volume chain (and the tank, n = 1) written by hand for GNU Octave's ode15s / ode15i.
%
% Same equations as chain_scipy.py (see its header): isothermal volumes joined by ISO 6358
% orifices, dp_i/dt = R T0 / V (w_i - w_(i+1)), with the analytic tridiagonal Jacobian given
% as a sparse matrix, so Octave's ode15s/ode15i (SUNDIALS IDA) use their sparse KLU path.
%
% usage: octave-cli chain_octave.m N V P0 P_UP P_DOWN C B M PR_LAM STOP INTERVAL RTOLS
%                                  ATOL_FACTOR NOMINAL METHOD REPEATS OUT_PREFIX NAMES
%   P_DOWN = nan for no downstream orifice; RTOLS comma-separated; METHOD ode15s or ode15i.
% Prints one line per tolerance:
%   octave method=M rtol=R solve_ms=T rows=.. csv=FILE
% solve_ms is the median over REPEATS of tic/toc around the solver call alone.
1;

% Orifice mass flows a->b and their derivatives by the port pressures.
function [w, dpa, dpb] = orifice_flows (pa, pb, P)
  forward = pa >= pb;
  p_hi = max (pa, pb);
  p_lo = min (pa, pb);
  pr = p_lo ./ p_hi;
  x = (pr - P.b) / (1 - P.b);
  g = max (1 - x .^ 2, 1e-300);
  sub = g .^ P.m;
  choked = pr <= P.b;
  laminar = pr > P.pr_lam;
  phi = sub;
  phi(choked) = 1;
  phi(laminar) = P.slope_lam * (1 - pr(laminar));
  mag = P.gain * p_hi .* phi;
  w = mag;
  w(! forward) = -mag(! forward);
  if (nargout > 1)
    dphi = P.m * sub ./ g .* (-2 * x / (1 - P.b));
    dphi(choked) = 0;
    dphi(laminar) = -P.slope_lam;
    d_hi = P.gain * (phi - pr .* dphi);
    d_lo = P.gain * dphi;
    dpa = d_hi;
    dpa(! forward) = -d_lo(! forward);
    dpb = d_lo;
    dpb(! forward) = -d_hi(! forward);
  endif
endfunction

% Port pressures of every orifice.
function [pa, pb] = ports (p, P)
  if (P.has_down)
    pa = [P.p_up; p];
    pb = [p; P.p_down];
  else
    pa = [P.p_up; p(1:end-1)];
    pb = p;
  endif
endfunction

function dp = chain_rhs (p, P)
  [pa, pb] = ports (p, P);
  w = orifice_flows (pa, pb, P);
  if (P.has_down)
    dp = P.k * (w(1:end-1) - w(2:end));
  else
    dp = P.k * (w - [w(2:end); 0]);
  endif
endfunction

function J = chain_jac (p, P)
  [pa, pb] = ports (p, P);
  [~, dpa, dpb] = orifice_flows (pa, pb, P);
  n = P.n;
  main = P.k * dpb(1:n);
  last = n - 1 + P.has_down;
  main(1:last) -= P.k * dpa(2:last+1);
  lower = P.k * dpa(2:n);
  upper = -P.k * dpb(2:n);
  J = spdiags ([[lower; 0], main, [0; upper]], [-1, 0, 1], n, n);
endfunction

args = argv ();
P.n = str2double (args{1});
P.V = str2double (args{2});
p0 = str2double (args{3});
P.p_up = str2double (args{4});
P.p_down = str2double (args{5});
P.has_down = ! isnan (P.p_down);
C = str2double (args{6});
P.b = str2double (args{7});
P.m = str2double (args{8});
P.pr_lam = str2double (args{9});
stop = str2double (args{10});
interval = str2double (args{11});
rtols = strsplit (args{12}, ",");
atol_factor = str2double (args{13});
nominal = str2double (args{14});
method = args{15};
repeats = str2double (args{16});
out_prefix = args{17};
names_pattern = args{18};

% Air and ISO 6358 reference state of components/Pneumo/Media/Air.mo.
R = 287.05; T0 = 293.15; rho0 = 1.185;
P.gain = C * rho0;
P.k = R * T0 / P.V;
if (P.pr_lam <= P.b)
  phi_lam = 1;
else
  phi_lam = (1 - ((P.pr_lam - P.b) / (1 - P.b)) ^ 2) ^ P.m;
endif
P.slope_lam = phi_lam / (1 - P.pr_lam);

rows = round (stop / interval) + 1;
tspan = (0:rows-1)' * interval;
y0 = p0 * ones (P.n, 1);
yp0 = chain_rhs (y0, P);
if (any (names_pattern == "%"))
  names = arrayfun (@(i) sprintf (names_pattern, i), 1:P.n, "UniformOutput", false);
else
  names = {names_pattern};
endif
I = speye (P.n);

for r = 1:numel (rtols)
  rtol = str2double (rtols{r});
  atol = atol_factor * rtol * nominal;
  times = zeros (repeats, 1);
  cpu_times = zeros (repeats, 1);
  for k = 1:repeats
    if (strcmp (method, "ode15s"))
      opts = odeset ("RelTol", rtol, "AbsTol", atol, "Jacobian", @(t, y) chain_jac (y, P));
      cpu_start = cputime ();
      tic ();
      [t, y] = ode15s (@(t, y) chain_rhs (y, P), tspan, y0, opts);
      times(k) = toc () * 1e3;
      cpu_times(k) = (cputime () - cpu_start) * 1e3;
    else
      opts = odeset ("RelTol", rtol, "AbsTol", atol, ...
                     "Jacobian", @(t, y, yp) deal (-chain_jac (y, P), I));
      cpu_start = cputime ();
      tic ();
      [t, y] = ode15i (@(t, y, yp) yp - chain_rhs (y, P), tspan, y0, yp0, opts);
      times(k) = toc () * 1e3;
      cpu_times(k) = (cputime () - cpu_start) * 1e3;
    endif
  endfor
  csv = sprintf ("%s_%s.csv", out_prefix, rtols{r});
  fid = fopen (csv, "w");
  fprintf (fid, "time,%s\n", strjoin (names, ","));
  fmt = [repmat("%.17g,", 1, P.n), "%.17g\n"];
  fprintf (fid, fmt, [t, y]');
  fclose (fid);
  printf ("octave method=%s rtol=%s solve_ms=%.3f solve_cpu_ms=%.3f rows=%d csv=%s\n", method, ...
          rtols{r}, median (times), median (cpu_times), numel (t), csv);
  fflush (stdout);
endfor
