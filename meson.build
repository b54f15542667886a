project('demtrace', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : ['c_std=c17', 'warning_level=2', 'buildtype=release',
                     'b_ndebug=if-release'])

# Bit-exact determinism: no contraction into FMA, no fast-math, no
# reassociation. The golden traces depend on these flags; the build identity
# recorded in every trace repeats them. The last two change no value: sqrt
# need not set errno, and no floating-point trap is ever enabled, so the
# compiler may evaluate both sides of a select; without them the contact
# law's loop cannot be vectorised (src/engine/contact_batch.c).
fp_args = ['-ffp-contract=off', '-fno-fast-math', '-fno-associative-math',
           '-fno-math-errno', '-fno-trapping-math']
add_project_arguments(fp_args, language : 'c')
add_project_arguments('-D_GNU_SOURCE', language : 'c')

cc = meson.get_compiler('c')
deps = [
  dependency('sqlite3'),
  dependency('libxxhash'),
  dependency('libzstd'),
  dependency('jansson'),
  dependency('zlib'),  # the VTK export's compressed arrays (src/export/vtk_binary.h)
  dependency('threads'),
  cc.find_library('m', required : false),
]
# MPI runs (src/parallel/): on where MPI is found, unless -Dmpi=disabled;
# the serial build and every serial test stay without it.
mpi_dep = dependency('mpi', language : 'c', required : get_option('mpi'))
if mpi_dep.found()
  deps += mpi_dep
endif

inc = include_directories('include', 'src')

# -Dfuzz=true (clang): libFuzzer's coverage in every object (tests/fuzz).
if get_option('fuzz')
  add_project_arguments('-fsanitize=fuzzer-no-link', language : 'c')
endif

subdir('include/demtrace')

# Each source folder appends its files here; the library is one archive.
demtrace_sources = []
# in the layers' order (docs/architecture.md): each includes only those above it here
subdir('src/common')
subdir('src/kpi')
subdir('src/models')
subdir('src/scene')
subdir('src/state')
subdir('src/integrators')
subdir('src/engine')
subdir('src/trace')
subdir('src/run')
subdir('src/parallel')
subdir('src/compare')
subdir('src/studies')
subdir('src/peers')
subdir('src/export')

build_flags = ' '.join(fp_args + get_option('c_args'))
config = configuration_data()
config.set_quoted('DT_VERSION', meson.project_version())
config.set_quoted('DT_COMPILER', cc.get_id() + ' ' + cc.version())
config.set_quoted('DT_BUILD_TYPE', get_option('buildtype'))
config.set_quoted('DT_BUILD_FLAGS', build_flags)
# the project's own floating-point flags, under which the value-neutral
# flags (-O, -march, ...) move no bit (src/trace/identity.c)
config.set_quoted('DT_FP_FLAGS', ' '.join(fp_args))
config.set_quoted('DT_CPU_FAMILY', host_machine.cpu_family())
configure_file(output : 'dt_build_config.h', configuration : config)
# The source revision, read from git at every build: a trace records it,
# so that "the golden's own build" names one tree (docs/determinism.md).
git = find_program('git', required : false)
revision_command = git.found() ? [git, '-C', meson.project_source_root(), 'describe', '--always', '--dirty',
                                  '--abbrev=12'] : ['false']
demtrace_sources += vcs_tag(command : revision_command, input : 'src/common/dt_revision.h.in',
                            output : 'dt_revision.h', fallback : 'unknown')

libdemtrace = static_library('demtrace', demtrace_sources,
  include_directories : inc, dependencies : deps, install : true)
demtrace_dep = declare_dependency(link_with : libdemtrace,
  include_directories : inc, dependencies : deps)
# The shared library is the same objects (a static library's are
# position-independent: meson's b_staticpic), for programs that link
# demtrace dynamically; the command and the tests link the archive. Not in
# the libFuzzer build, whose coverage hooks only a harness's link provides.
libdemtrace_linked = libdemtrace
if not get_option('fuzz')
  assert(get_option('b_staticpic'), 'the shared library reuses the archive\'s objects: needs b_staticpic=true')
  libdemtrace_linked = shared_library('demtrace', objects : libdemtrace.extract_all_objects(recursive : true),
    dependencies : deps, version : meson.project_version(), install : true)
endif
# pkg-config --cflags --libs demtrace; the dependencies are Requires.private,
# what a static link needs.
import('pkgconfig').generate(libdemtrace_linked,
  name : 'demtrace', description : 'deterministic DEM engine and its trace toolkit',
  requires_private : ['sqlite3', 'libxxhash', 'libzstd', 'jansson', 'zlib'], libraries_private : ['-lm', '-pthread'])

# Installed beside the command: the figures package `demtrace report` runs
# (found relative to the command, src/cli/cmd_report.c), the man pages and
# the bash completion made from the commands' --help texts (src/cli/meson.build).
demtrace_datadir = get_option('datadir') / 'demtrace'
install_subdir('scripts/figures', install_dir : demtrace_datadir, exclude_directories : ['__pycache__'])

subdir('src/cli')
subdir('python')
subdir('tests')
