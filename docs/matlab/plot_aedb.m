% ADBSat's own database plot (ADBSat's examples/example_ADBSatFcn.m, its last lines) on a database
% written by fmfray:  fmfray sweep MESH --alpha -45:45:1 --beta -45:45:1 --format mat --out db.mat
% Run in MATLAB or GNU Octave (run changes into this folder: give full paths):
%   file = '/path/db.mat'; out = '/path/cd.png'; run('docs/matlab/plot_aedb.m')
if ~exist('file', 'var'), file = 'db.mat'; end
if ~exist('out', 'var'), out = 'aedb_cd.png'; end

load(file, 'aedb')
figure('visible', 'off')
contourf((aedb.aos).*(180/pi), aedb.aoa.*(180/pi), aedb.aero.Cf_wX)
colorbar
xlabel('Angle of Sideslip')
ylabel('Angle of Attack')
title('Drag Force Coefficient')
print('-dpng', '-r80', out)

% What fmfray added, and where the middle of the grid is.
i = ceil(size(aedb.aoa, 1) / 2); j = ceil(size(aedb.aoa, 2) / 2);
inputs = jsondecode(aedb.fmfray.inputs);
printf('grid %d x %d; at alpha %.17g deg, beta %.17g deg: Cf_wX %.17g Cm_BY %.17g; model %s, shadow %s\n', ...
       size(aedb.aoa, 1), size(aedb.aoa, 2), aedb.fmfray.alpha_deg(i), aedb.fmfray.beta_deg(j), ...
       aedb.aero.Cf_wX(i, j), aedb.aero.Cm_BY(i, j), aedb.param_eq.gsi_model, inputs.shadow);
