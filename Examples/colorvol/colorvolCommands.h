/*=========================================================================
 *
 *  colorvol: the commands, one file each, and their help texts.
 *
 *=========================================================================*/
#ifndef colorvolCommands_h
#define colorvolCommands_h

namespace colorvol
{
/** Each command takes the whole command line (argv[1] is its name) and returns the exit code:
 * 0 ok; it throws UsageError (exit 2) or Failure (exit 1). */
int
Render(int argc, char * argv[]);
int
Opacity(int argc, char * argv[]);
int
Phantom(int argc, char * argv[]);
int
Figures(int argc, char * argv[]);
int
RankTF(int argc, char * argv[]);
int
Compare(int argc, char * argv[]);
int
View(int argc, char * argv[]);

extern const char * const RenderHelp;
extern const char * const OpacityHelp;
extern const char * const PhantomHelp;
extern const char * const FiguresHelp;
extern const char * const RankHelp;
extern const char * const CompareHelp;
extern const char * const ViewHelp;
} // namespace colorvol

/** The tool as a function (main, and the fuzzers): the command's exit code, every error reported
 * in one line on standard error. */
int
ColorvolMain(int argc, char * argv[]);

#endif
